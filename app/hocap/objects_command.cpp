// `hocap objects list [TEXT] | show ID | add MESH --id ID --name NAME [--units mm|m] [--bake]
// [--symmetry SPEC] | set ID [--name NAME] [--symmetry SPEC] [--keypoints V,V,...] | attach ID SEQ`,
// each with [--registry FILE] [--json]: the object registry the GUI's chooser shows.
#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "commands.h"
#include "eval/object_keypoints.h"
#include "io/format_error.h"
#include "io/sequence.h"
#include "objects/object_attach.h"
#include "objects/object_import.h"
#include "objects/object_registry.h"

namespace hocap::cli {
namespace {

struct ObjectsOptions {
  std::string registry;
  bool json = false;
  std::string filter;  // list
  std::string id;      // show, add
  std::string mesh;    // add
  std::string name;    // add
  std::string units;   // add: empty = the proposal
  bool bake = false;   // add
  std::optional<std::string> symmetry;   // add, set: objects::parseSymmetry's text
  std::optional<std::string> newName;    // set
  std::optional<std::string> keypoints;  // set: comma-separated vertex ids of the cleaned mesh
  std::string sequence;                  // attach
};

std::vector<int> parseKeypoints(const std::string& text) {
  std::vector<int> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const auto comma = std::min(text.find(',', pos), text.size());
    const std::string item = text.substr(pos, comma - pos);
    std::size_t used = 0;
    int v = -1;
    try {
      v = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || item.empty() || v < 0) throw std::invalid_argument("keypoints: '" + item + "' is not a vertex id (0 or more)");
    out.push_back(v);
    pos = comma + 1;
  }
  if (text.empty() || text.back() == ',') throw std::invalid_argument("keypoints: '" + text + "' is not a list of vertex ids");
  if (const auto problem = eval::keypointCountProblem(out.size()); !problem.empty()) throw std::invalid_argument("keypoints: " + problem);
  return out;
}

nlohmann::json recordJson(const objects::ObjectRecord& r) {
  nlohmann::json sym{{"kind", "none"}};
  if (r.symmetry.kind == objects::Symmetry::Kind::Continuous) {
    sym = {{"kind", "continuous"}, {"axis", {r.symmetry.axis.x(), r.symmetry.axis.y(), r.symmetry.axis.z()}}};
  } else if (r.symmetry.kind == objects::Symmetry::Kind::Discrete) {
    nlohmann::json rs = nlohmann::json::array();
    for (const auto& m : r.symmetry.rotations)
      rs.push_back({{m(0, 0), m(0, 1), m(0, 2)}, {m(1, 0), m(1, 1), m(1, 2)}, {m(2, 0), m(2, 1), m(2, 2)}});
    sym = {{"kind", "discrete"}, {"rotations", rs}};
  }
  return {{"id", r.id},
          {"name", r.name},
          {"textured_mesh", r.textured_mesh.generic_string()},
          {"cleaned_mesh", r.cleaned_mesh.generic_string()},
          {"keypoint_vertices", r.keypoint_vertices},
          {"symmetry", sym},
          {"units_scale", r.units_scale},
          {"created", r.created},
          {"modified", r.modified}};
}

int list(const objects::ObjectRegistry& reg, const ObjectsOptions& opt) {
  const auto rows = reg.search(opt.filter);
  if (opt.json) {
    nlohmann::json out{{"registry", reg.file().string()}, {"objects", nlohmann::json::array()}};
    for (const auto& r : rows) out["objects"].push_back(recordJson(r));
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  for (const auto& r : rows) std::cout << r.id << "  " << r.name << "\n";
  std::cerr << rows.size() << " object" << (rows.size() == 1 ? "" : "s") << " in " << reg.file().string() << "\n";
  return 0;
}

int show(const objects::ObjectRegistry& reg, const ObjectsOptions& opt) {
  const auto r = reg.find(opt.id);
  if (!r) {
    std::cerr << "hocap objects show: " << reg.file().string() << ": no object with id " << opt.id << "\n";
    return 2;
  }
  const auto j = recordJson(*r);
  if (opt.json) {
    std::cout << nlohmann::json{{"registry", reg.file().string()}, {"object", j}}.dump(2) << "\n";
    return 0;
  }
  for (const char* key : {"id", "name", "textured_mesh", "cleaned_mesh", "units_scale", "created", "modified"})
    std::cout << key << std::string(15 - std::string(key).size(), ' ') << (j[key].is_string() ? j[key].get<std::string>() : j[key].dump())
              << "\n";
  std::cout << "keypoints      " << j["keypoint_vertices"].dump() << "\nsymmetry       " << objects::describeSymmetry(r->symmetry) << "\n";
  return 0;
}

int add(objects::ObjectRegistry& reg, const ObjectsOptions& opt) {
  objects::MeshInspection mesh;
  try {
    mesh = objects::inspectMesh(opt.mesh);
  } catch (const io::FormatError& e) {
    std::cerr << "hocap objects add: " << e.what() << "\n";
    return 2;
  }
  auto units = mesh.proposal.units;
  if (!opt.units.empty()) {
    units = *objects::parseUnits(opt.units);  // CLI11 checked the value
  } else {
    std::cerr << "units: " << objects::unitsName(units) << " (proposed: largest extent " << mesh.proposal.extent << "; --units to override)\n";
  }
  if (reg.contains(opt.id)) {
    std::cerr << "hocap objects add: " << reg.file().string() << ": an object with id " << opt.id << " is already registered\n";
    return 2;
  }
  auto record = objects::recordForMesh(opt.mesh, opt.id, opt.name, units);
  if (opt.symmetry) record.symmetry = objects::parseSymmetry(*opt.symmetry);
  const auto stored = reg.add(record);
  nlohmann::json out{{"registry", reg.file().string()},
                     {"object", recordJson(stored)},
                     {"proposal", {{"units", objects::unitsName(mesh.proposal.units)}, {"extent", mesh.proposal.extent}}}};
  if (opt.bake) {
    const std::atomic<bool> never{false};
    const auto baked = objects::bakeObjectSdf(stored, {}, never);
    out["sdf_cache"] = baked.cache_file.string();
    std::cerr << "SDF grid " << baked.grid.dims.transpose() << " cached in " << baked.cache_file.string() << "\n";
  }
  if (opt.json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::cout << stored.id << "  " << stored.name << "  (" << objects::unitsName(units) << ", " << mesh.vertices << " vertices)\n";
  }
  return 0;
}

int set(objects::ObjectRegistry& reg, const ObjectsOptions& opt) {
  auto r = reg.find(opt.id);
  if (!r) {
    std::cerr << "hocap objects set: " << reg.file().string() << ": no object with id " << opt.id << "\n";
    return 2;
  }
  if (opt.newName) r->name = *opt.newName;
  if (opt.symmetry) r->symmetry = objects::parseSymmetry(*opt.symmetry);
  if (opt.keypoints) r->keypoint_vertices = parseKeypoints(*opt.keypoints);
  const auto stored = reg.update(*r);
  if (opt.json) std::cout << nlohmann::json{{"registry", reg.file().string()}, {"object", recordJson(stored)}}.dump(2) << "\n";
  else std::cout << stored.id << "  " << stored.name << "  symmetry " << objects::describeSymmetry(stored.symmetry) << "\n";
  return 0;
}

int attach(const objects::ObjectRegistry& reg, const ObjectsOptions& opt) {
  const auto r = reg.find(opt.id);
  if (!r) {
    std::cerr << "hocap objects attach: " << reg.file().string() << ": no object with id " << opt.id << "\n";
    return 2;
  }
  auto load = io::loadSequence(opt.sequence);
  if (!load.sequence) {
    std::cerr << "hocap objects attach: " << opt.sequence << ": not a recording";
    for (const auto& p : load.problems) std::cerr << "\n  " << p.file << ": " << p.message;
    std::cerr << "\n";
    return 2;
  }
  try {
    const auto done = objects::attachObject(*load.sequence, *r);
    nlohmann::json files = nlohmann::json::array();
    for (const auto& f : done.written) files.push_back(f.string());
    if (opt.json) {
      std::cout << nlohmann::json{{"object", r->id}, {"sequence", opt.sequence}, {"meta_backup", done.meta_backup.string()}, {"written", files}}.dump(2)
                << "\n";
    } else {
      std::cout << r->id << " added to " << opt.sequence << " (meta.yaml kept as " << done.meta_backup.filename().string() << ")\n";
      for (const auto& f : done.written) std::cout << "  wrote " << f.string() << "\n";
    }
  } catch (const io::FormatError& e) {
    std::cerr << "hocap objects attach: " << e.what() << "\n";
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << "hocap objects attach: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

int runObjects(CLI::App* cmd, ObjectsOptions& opt) {
  const std::filesystem::path file = opt.registry.empty() ? objects::ObjectRegistry::defaultPath() : std::filesystem::path(opt.registry);
  try {
    objects::ObjectRegistry reg(file);
    if (cmd->got_subcommand("list")) return list(reg, opt);
    if (cmd->got_subcommand("show")) return show(reg, opt);
    if (cmd->got_subcommand("add")) return add(reg, opt);
    if (cmd->got_subcommand("set")) return set(reg, opt);
    if (cmd->got_subcommand("attach")) return attach(reg, opt);
  } catch (const std::invalid_argument& e) {
    std::cerr << "hocap objects: " << e.what() << "\n";
    return 2;
  } catch (const objects::RegistryBusy& e) {
    std::cerr << "hocap objects: " << e.what() << "\n";
    return 1;  // nothing wrong with the input: the same command works once the other writer is done
  } catch (const objects::RegistryError& e) {
    std::cerr << "hocap objects: " << e.what() << "\n";
    return 2;
  }
  return 2;
}

}  // namespace

CommandRunner addObjectsCommand(CLI::App& app) {
  auto opt = std::make_shared<ObjectsOptions>();
  auto* cmd = app.add_subcommand("objects", "List, show, add and change objects of the object registry");
  cmd->require_subcommand(1);
  auto common = [&](CLI::App* sub) {
    sub->add_option("--registry", opt->registry,
                    "the registry file (default: $HOCAP_REGISTRY, then $XDG_DATA_HOME/hocap-studio/objects.sqlite, then "
                    "~/.local/share/hocap-studio/objects.sqlite)");
    sub->add_flag("--json", opt->json, "print one JSON document on stdout");
  };
  auto* listCmd = cmd->add_subcommand("list", "Every object (id, name), or those whose id or name contains TEXT");
  listCmd->add_option("TEXT", opt->filter, "a part of an id or name, case ignored");
  common(listCmd);
  auto* showCmd = cmd->add_subcommand("show", "All fields of one object");
  showCmd->add_option("ID", opt->id, "object id, e.g. G01_1")->required();
  common(showCmd);
  auto* addCmd = cmd->add_subcommand("add", "Register a mesh file (any format assimp reads) as a new object");
  addCmd->add_option("MESH", opt->mesh, "the mesh file (OBJ, PLY, STL, OFF, glTF, ...)")->required();
  addCmd->add_option("--id", opt->id, "the new object's id (unique)")->required();
  addCmd->add_option("--name", opt->name, "its name (names may repeat)")->required();
  addCmd->add_option("--units", opt->units, "units of the file's coordinates (default: proposed from its size)")
      ->check(CLI::IsMember({"mm", "m"}));
  addCmd->add_flag("--bake", opt->bake, "also bake its SDF grid into the pipeline's cache");
  const char* symmetryHelp =
      "the shape's symmetry, which pose fusion and the evaluation compare poses up to: none, continuous:AXIS (a bottle: "
      "continuous:z), discrete:AXIS:N (N-fold about AXIS: a box discrete:z:2); AXIS is x, y, z or X,Y,Z in the object's frame";
  addCmd->add_option("--symmetry", opt->symmetry, symmetryHelp);
  common(addCmd);
  auto* setCmd = cmd->add_subcommand("set", "Change a registered object's name, symmetry or keypoint vertices");
  setCmd->add_option("ID", opt->id, "object id")->required();
  setCmd->add_option("--name", opt->newName, "the new name");
  setCmd->add_option("--symmetry", opt->symmetry, symmetryHelp);
  setCmd->add_option("--keypoints", opt->keypoints, "vertex ids of the cleaned mesh for validation labels, e.g. 12,840,3310,5021");
  common(setCmd);
  auto* attachCmd = cmd->add_subcommand("attach", "Add a registered object to a recording: its id to meta.yaml, its meshes (in metres) to models/<id>/");
  attachCmd->add_option("ID", opt->id, "object id")->required();
  attachCmd->add_option("SEQ", opt->sequence, "the recording's folder")->required();
  common(attachCmd);
  return [cmd, opt] { return runObjects(cmd, *opt); };
}

}  // namespace hocap::cli
