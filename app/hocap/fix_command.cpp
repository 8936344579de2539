// `hocap fix SEQ --frame F ...`: the review window's fixes from a script. Each fix is one undo
// step of the recording's studio session (the window's Edit > Undo takes it back), written to
// processed/studio/constraints.json as the window writes it; `--run` then re-optimises around
// the frame as the window's Ctrl+R does, through the same run request and job.
#include <cmath>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "hands/mano_model.h"
#include "io/format_error.h"
#include "io/sequence.h"
#include "pipeline/annotation_scene.h"
#include "pipeline/pipeline_job.h"
#include "pipeline/run_request.h"
#include "pipeline/segmentation_source.h"
#include "review/fixes.h"
#include "review/studio_session.h"
#include "run_options.h"

namespace hocap::cli {
namespace {

struct FixArgs {
  std::string sequence;
  int frame = -1;
  std::string holdObject, pose;     // --hold-object ID --pose qx,qy,qz,qw,x,y,z
  std::string nudgeObject, by;      // --nudge-object ID --by dx,dy,dz[,deg]
  std::string holdJoint, world;     // --hold-joint SIDE:J --world x,y,z
  std::string dragJoint, view, to;  // --drag-joint SIDE:J --view SERIAL --to u,v
  std::string release;              // an object id, right or left
  std::string swapHands;            // A:B
  bool list = false;
  bool run = false;
  int radius = 10;
  pipeline::RunRequest request;
  std::vector<std::string> params;
};

std::vector<double> numbers(const std::string& text, const std::string& option, std::size_t min, std::size_t max) {
  std::vector<double> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || !std::isfinite(v)) throw std::invalid_argument(option + " " + text + ": '" + item + "' is not a number");
    out.push_back(v);
  }
  if (out.size() < min || out.size() > max)
    throw std::invalid_argument(option + " " + text + ": expected " + std::to_string(min) + (max > min ? " to " + std::to_string(max) : "") + " comma-separated numbers");
  return out;
}

// "right:8" -> side 0, joint 8.
std::pair<int, int> sideJoint(const std::string& text, const std::string& option) {
  const auto colon = text.find(':');
  const std::string side = text.substr(0, colon);
  if ((side != "right" && side != "left") || colon == std::string::npos)
    throw std::invalid_argument(option + " " + text + ": expected right:J or left:J with J a joint 0..20 (MediaPipe order)");
  const auto j = numbers(text.substr(colon + 1), option, 1, 1)[0];
  if (j != std::floor(j) || j < 0 || j > 20) throw std::invalid_argument(option + " " + text + ": the joint is one of 0..20");
  return {side == "right" ? 0 : 1, static_cast<int>(j)};
}

const io::SequenceObject& objectOf(const io::Sequence& seq, const std::string& id) {
  for (const auto& o : seq.objects)
    if (o.id == id) return o;
  std::string known;
  for (const auto& o : seq.objects) known += (known.empty() ? "" : ", ") + o.id;
  throw std::invalid_argument("no object '" + id + "' in this recording (its objects: " + known + ")");
}

nlohmann::json fixesJson(const pipeline::Constraints& c) { return nlohmann::json::parse(pipeline::constraintsJson(c)); }

int runFix(FixArgs a) {
  const auto load = io::loadSequence(a.sequence);
  if (!load.sequence) {
    for (const auto& p : load.problems) std::cerr << "hocap fix: " << p.file << ": " << p.message << "\n";
    return 2;
  }
  const auto& seq = *load.sequence;
  const auto root = a.request.workspace.empty() ? seq.folder : a.request.workspace;
  try {
    review::StudioSession session(seq, root);
    for (const auto& p : session.problems()) std::cerr << "hocap fix: " << p << "\n";
    const int edits = !a.holdObject.empty() + !a.nudgeObject.empty() + !a.holdJoint.empty() + !a.dragJoint.empty() + !a.release.empty() + !a.swapHands.empty();
    if (edits > 1) throw std::invalid_argument("one fix per call: --hold-object, --nudge-object, --hold-joint, --drag-joint, --release or --swap-hands");
    const bool needsFrame = edits > 0 && a.swapHands.empty();
    if ((needsFrame || a.run) && (a.frame < 0 || a.frame >= seq.numFrames()))
      throw std::invalid_argument("--frame " + std::to_string(a.frame) + ": the recording has frames 0.." + std::to_string(seq.numFrames() - 1));
    const std::string at = " at frame " + std::to_string(a.frame);
    if (!a.holdObject.empty()) {
      objectOf(seq, a.holdObject);
      const auto v = numbers(a.pose, "--pose", 7, 7);
      const Eigen::Quaterniond q(v[3], v[0], v[1], v[2]);
      if (std::abs(q.norm() - 1) > 1e-3) throw std::invalid_argument("--pose " + a.pose + ": the quaternion qx,qy,qz,qw is not of unit length");
      Eigen::Isometry3d worldFromObject = Eigen::Isometry3d::Identity();
      worldFromObject.linear() = q.normalized().toRotationMatrix();
      worldFromObject.translation() = Eigen::Vector3d(v[4], v[5], v[6]);
      session.editConstraints("hold " + a.holdObject + " pose" + at, [&](pipeline::Constraints& c) { review::holdObjectPose(c, a.holdObject, a.frame, worldFromObject); });
    } else if (!a.nudgeObject.empty() || !a.holdJoint.empty() || !a.dragJoint.empty()) {
      // The poses the window shows: the joint refinement's, else object-track's and hand-fit's.
      const auto ctx = pipeline::makeContext(seq, a.request);
      const auto poses = pipeline::readAnnotationPoses(ctx);
      if (!a.nudgeObject.empty()) {
        objectOf(seq, a.nudgeObject);
        const auto v = numbers(a.by, "--by", 3, 4);
        std::size_t k = 0;
        while (seq.objects[k].id != a.nudgeObject) ++k;
        const auto computed = k < poses.objects.size() ? poses.objects[k][static_cast<std::size_t>(a.frame)] : std::nullopt;
        const auto start = review::shownObjectPose(session.constraints(), a.nudgeObject, a.frame, computed);
        if (!start) throw std::invalid_argument("no pose of " + a.nudgeObject + at + " to nudge from: run object-track first, or --hold-object it");
        const auto next = review::nudged(*start, Eigen::Vector3d(v[0], v[1], v[2]), v.size() > 3 ? v[3] : 0.0);
        session.editConstraints("hold " + a.nudgeObject + " pose" + at, [&](pipeline::Constraints& c) { review::holdObjectPose(c, a.nudgeObject, a.frame, next); });
      } else {
        const auto [side, joint] = sideJoint(a.holdJoint.empty() ? a.dragJoint : a.holdJoint, a.holdJoint.empty() ? "--drag-joint" : "--hold-joint");
        Eigen::Vector3d target;
        if (!a.holdJoint.empty()) {
          const auto v = numbers(a.world, "--world", 3, 3);
          target = Eigen::Vector3d(v[0], v[1], v[2]);
        } else {
          const auto* cam = seq.camera(a.view);
          if (!cam) throw std::invalid_argument("--view " + a.view + ": no such camera serial in this recording");
          const auto uv = numbers(a.to, "--to", 2, 2);
          // The joints as the window shows them: hand-fit's (or joint's) MANO pose through the
          // model, with the held ones in their place. Without a MANO model only a held joint moves.
          review::HandJoints computed;
          std::vector<std::string> skipped;
          const pipeline::SceneMeshes meshes(seq, a.request.mano_dir, &skipped);
          const auto& pose = poses.hands[static_cast<std::size_t>(side)];
          if (meshes.mano(side) && static_cast<std::size_t>(a.frame) < pose.size() && pose[static_cast<std::size_t>(a.frame)]) {
            const auto o = hands::forward(*meshes.mano(side), *pose[static_cast<std::size_t>(a.frame)], poses.betas);
            for (int j = 0; j < 21; ++j) computed[static_cast<std::size_t>(j)] = o.joints21.row(j).transpose();
          }
          const auto shown = review::shownHandJoints(session.constraints(), side, a.frame, computed);
          if (!shown[static_cast<std::size_t>(joint)])
            throw std::invalid_argument("--drag-joint: no " + std::string(review::sideName(side)) + " joint " + std::to_string(joint) + at +
                                        " to drag (no hand-fit pose there, or no MANO model: --mano-dir); --hold-joint it at a world point instead");
          const auto moved = review::dragTarget(pipeline::pinhole(*cam), *shown[static_cast<std::size_t>(joint)], {uv[0], uv[1]});
          if (!moved) throw std::invalid_argument("--drag-joint: the joint is behind camera " + a.view);
          target = *moved;
        }
        session.editConstraints("hold " + std::string(review::sideName(side)) + " joint " + std::to_string(joint) + at,
                                [&](pipeline::Constraints& c) { review::holdJoint(c, side, a.frame, joint, target); });
      }
    } else if (!a.release.empty()) {
      const bool hand = a.release == "right" || a.release == "left";
      if (!hand) objectOf(seq, a.release);
      session.editConstraints("release fixes" + at, [&](pipeline::Constraints& c) {
        review::releaseFixes(c, a.frame, hand ? std::string() : a.release, hand ? (a.release == "right" ? 0 : 1) : -1);
      });
    } else if (!a.swapHands.empty()) {
      const auto range = pipeline::parseFrameRange(a.swapHands, seq.numFrames());
      session.editConstraints("swap hands " + range.text(), [&](pipeline::Constraints& c) { review::swapHands(c, range); });
    }
    if (a.list || (edits == 0 && !a.run)) std::cout << fixesJson(session.constraints()).dump(2) << "\n";
    else if (edits > 0) std::cout << "hocap fix: " << session.undoText() << " (undo in the window: Edit > Undo)\n";
    if (!a.run) return 0;

    // Re-optimise around the frame: the stages the fixes there need, on the window around it.
    const auto stages = review::stagesForFixesAt(session.constraints(), a.frame);
    if (stages.empty()) throw std::invalid_argument("--run: no fix holds anything" + at + ": nothing to re-optimise");
    const auto window = review::fixWindow(a.frame, a.radius, seq.numFrames());
    applyParams(a.params, a.request);
    a.request.stages.clear();
    for (const auto& s : stages) a.request.stages += (a.request.stages.empty() ? "" : ",") + s;
    a.request.frames = window.text();
    auto prepared = pipeline::prepareRun(seq, a.request);
    const int token = session.beginStageRun(prepared.stages, "re-optimise around frame " + std::to_string(a.frame));
    pipeline::PipelineJob::Callbacks callbacks;
    callbacks.stageChanged = [](const pipeline::StageStatus& st) {
      if (st.state == pipeline::StageState::Done) std::cout << st.stage << ": done in " << st.result.seconds << " s\n";
      if (st.state == pipeline::StageState::Failed) std::cout << st.stage << ": FAILED: " << st.result.error << "\n";
    };
    pipeline::PipelineJob job(prepared.stages, std::move(prepared.context), callbacks);
    job.start();
    job.wait();
    const auto snap = job.snapshot();
    bool committed = false;
    for (const auto& s : snap.stages) committed |= s.state == pipeline::StageState::Done;
    session.finishStageRun(token, prepared.stages, committed);
    std::cout << "hocap fix: " << (snap.ok ? "re-optimised " : "re-optimisation stopped on ") << window.text() << " (" << a.request.stages << ")\n";
    return snap.ok ? 0 : 1;
  } catch (const io::FormatError& e) {
    std::cerr << "hocap fix: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "hocap fix: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace

CommandRunner addFixCommand(CLI::App& app) {
  auto a = std::make_shared<FixArgs>();
  auto* cmd = app.add_subcommand("fix", "The review window's fixes from a script: hold, nudge, release, swap; --run re-optimises around the frame");
  cmd->add_option("SEQ", a->sequence, "sequence folder")->required();
  cmd->add_option("--frame", a->frame, "the frame the fix is on");
  cmd->add_option("--hold-object", a->holdObject, "hold this object at --pose on the frame");
  cmd->add_option("--pose", a->pose, "with --hold-object: world_from_object as qx,qy,qz,qw,x,y,z (metres)");
  cmd->add_option("--nudge-object", a->nudgeObject, "move this object from the pose it is shown at (held, else the pipeline's) by --by");
  cmd->add_option("--by", a->by, "with --nudge-object: dx,dy,dz in metres (world axes)[,degrees about world z]");
  cmd->add_option("--hold-joint", a->holdJoint, "right:J or left:J: hold this hand joint at --world on the frame");
  cmd->add_option("--world", a->world, "with --hold-joint: x,y,z in metres");
  cmd->add_option("--drag-joint", a->dragJoint, "right:J or left:J: move a held joint across camera --view to pixel --to, keeping its depth (the window's drag)");
  cmd->add_option("--view", a->view, "with --drag-joint: the camera serial");
  cmd->add_option("--to", a->to, "with --drag-joint: u,v in full-resolution pixels");
  cmd->add_option("--release", a->release, "an object id, right or left: drop that one's fixes on the frame");
  cmd->add_option("--swap-hands", a->swapHands, "A:B: exchange the right and left hands on these frames");
  cmd->add_flag("--list", a->list, "print the recording's fixes (constraints.json) after the change");
  cmd->add_flag("--run", a->run, "re-optimise around --frame: the stages its fixes need, on +-radius frames");
  cmd->add_option("--radius", a->radius, "with --run: frames each side of --frame (default 10)")->check(CLI::Range(0, 100000));
  cmd->add_option("--workspace", a->request.workspace, "where the studio files and results are, if not under SEQ/");
  addRunRequestOptions(cmd, a->request, a->params);
  return [a] { return runFix(*a); };
}

}  // namespace hocap::cli
