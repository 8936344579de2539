// `hocap labels sample SEQ... --name NAME [--count N] [--seed S] | list | export NAME SEQ
// --annotator A --out FILE | import NAME SEQ FILE --annotator A | agreement NAME --annotators A B`,
// each with [--registry FILE] [--json]: validation label sets in the object registry's file.
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "eval/label_store.h"
#include "eval/object_keypoints.h"
#include "io/atomic_write.h"
#include "io/format_error.h"
#include "io/mesh_io.h"
#include "io/sequence.h"
#include "objects/object_registry.h"

namespace hocap::cli {
namespace {

struct LabelsOptions {
  std::string registry;
  bool json = false;
  std::vector<std::string> sequences;  // sample
  std::string name;
  int count = 800;
  std::uint64_t seed = 1;
  std::string sequence;   // export, import
  std::string annotator;  // export, import
  std::string file;       // export (--out), import
  std::vector<std::string> annotators;  // agreement
};

io::Sequence loadOrThrow(const std::string& folder) {
  auto load = io::loadSequence(folder);
  if (!load.sequence) {
    std::string why = load.problems.empty() ? "not a recording" : load.problems.front().message;
    throw io::FormatError(folder, why);
  }
  return std::move(*load.sequence);
}

int sample(objects::ObjectRegistry& reg, const LabelsOptions& opt) {
  std::vector<io::Sequence> seqs;
  for (const auto& s : opt.sequences) seqs.push_back(loadOrThrow(s));
  std::vector<const io::Sequence*> ptrs;
  for (const auto& s : seqs) ptrs.push_back(&s);
  const auto images = eval::sampleLabelImages(ptrs, opt.count, opt.seed);
  eval::LabelStore store(reg);
  store.createSet(opt.name, opt.seed, images);
  if (opt.json) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& i : images) list.push_back({{"index", i.index}, {"sequence", i.sequence}, {"serial", i.serial}, {"frame", i.frame}});
    std::cout << nlohmann::json{{"registry", reg.file().string()}, {"name", opt.name}, {"seed", opt.seed}, {"images", list}}.dump(2) << "\n";
  } else {
    std::cout << "label set " << opt.name << ": " << images.size() << " images from " << seqs.size() << " recording"
              << (seqs.size() == 1 ? "" : "s") << " (seed " << opt.seed << ") in " << reg.file().string() << "\n";
  }
  return 0;
}

int list(objects::ObjectRegistry& reg, const LabelsOptions& opt) {
  const auto sets = eval::LabelStore(reg).sets();
  if (opt.json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& s : sets)
      out.push_back({{"name", s.name}, {"seed", s.seed}, {"images", s.images}, {"labelled_images", s.labelled_images}, {"annotators", s.annotators}, {"created", s.created}});
    std::cout << nlohmann::json{{"registry", reg.file().string()}, {"label_sets", out}}.dump(2) << "\n";
    return 0;
  }
  for (const auto& s : sets) {
    std::cout << s.name << "  " << s.labelled_images << "/" << s.images << " labelled";
    for (const auto& a : s.annotators) std::cout << "  " << a;
    std::cout << "\n";
  }
  return 0;
}

int exportSet(objects::ObjectRegistry& reg, const LabelsOptions& opt) {
  const auto seq = loadOrThrow(opt.sequence);
  const auto j = eval::LabelStore(reg).exportJson(opt.name, seq, opt.annotator, eval::sequenceKeypoints(seq, reg.file()));
  io::writeFileAtomic(opt.file, j.dump(1) + "\n");
  std::cout << j["images"].size() << " images of " << opt.sequence << " by " << opt.annotator << " written to " << opt.file << "\n";
  return 0;
}

int importSet(objects::ObjectRegistry& reg, const LabelsOptions& opt) {
  const auto seq = loadOrThrow(opt.sequence);
  const int n = eval::LabelStore(reg).importJson(opt.name, seq, opt.annotator, opt.file);
  std::cout << n << " labels of " << opt.annotator << " stored in label set " << opt.name << "\n";
  return 0;
}

int agreement(objects::ObjectRegistry& reg, const LabelsOptions& opt) {
  const auto a = eval::LabelStore(reg).agreement(opt.name, opt.annotators.at(0), opt.annotators.at(1));
  if (opt.json) {
    std::cout << nlohmann::json{{"label_set", opt.name},
                                {"annotators", opt.annotators},
                                {"common_targets", a.common_targets},
                                {"mean_px", a.mean_px},
                                {"max_px", a.max_px},
                                {"visibility_disagreements", a.visibility_disagreements}}
                     .dump(2)
              << "\n";
  } else {
    std::printf("%s vs %s: %.2f px mean (max %.2f) over %d targets both placed; %d said visible by one only\n", opt.annotators[0].c_str(),
                opt.annotators[1].c_str(), a.mean_px, a.max_px, a.common_targets, a.visibility_disagreements);
  }
  return 0;
}

int runLabels(CLI::App* cmd, LabelsOptions& opt) {
  const std::filesystem::path file = opt.registry.empty() ? objects::ObjectRegistry::defaultPath() : std::filesystem::path(opt.registry);
  try {
    objects::ObjectRegistry reg(file);
    if (cmd->got_subcommand("sample")) return sample(reg, opt);
    if (cmd->got_subcommand("list")) return list(reg, opt);
    if (cmd->got_subcommand("export")) return exportSet(reg, opt);
    if (cmd->got_subcommand("import")) return importSet(reg, opt);
    if (cmd->got_subcommand("agreement")) return agreement(reg, opt);
  } catch (const objects::RegistryBusy& e) {
    std::cerr << "hocap labels: " << e.what() << "\n";
    return 1;
  } catch (const objects::RegistryError& e) {
    std::cerr << "hocap labels: " << e.what() << "\n";
    return 2;
  } catch (const io::FormatError& e) {
    std::cerr << "hocap labels: " << e.what() << "\n";
    return 2;
  }
  return 2;
}

}  // namespace

CommandRunner addLabelsCommand(CLI::App& app) {
  auto opt = std::make_shared<LabelsOptions>();
  auto* cmd = app.add_subcommand("labels", "Validation label sets: sample images, export and import labels, annotators' agreement");
  cmd->require_subcommand(1);
  auto common = [&](CLI::App* sub) {
    sub->add_option("--registry", opt->registry, "the registry file that holds the label sets (default: as `hocap objects`)");
    sub->add_flag("--json", opt->json, "print one JSON document on stdout");
  };
  auto* sampleCmd = cmd->add_subcommand("sample", "Draw a seeded, stratified set of RealSense images to label from one or many recordings");
  sampleCmd->add_option("SEQ", opt->sequences, "recording folders")->required();
  sampleCmd->add_option("--name", opt->name, "the label set's name (unique)")->required();
  sampleCmd->add_option("--count", opt->count, "images to draw (the paper: 800)")->check(CLI::Range(1, 1000000));
  sampleCmd->add_option("--seed", opt->seed, "random seed: the same seed draws the same images");
  common(sampleCmd);
  auto* listCmd = cmd->add_subcommand("list", "The label sets, how far each is labelled and by whom");
  common(listCmd);
  auto* exportCmd = cmd->add_subcommand("export", "One annotator's labels of a recording's images as the JSON of `hocap eval --labels`");
  exportCmd->add_option("NAME", opt->name, "label set")->required();
  exportCmd->add_option("SEQ", opt->sequence, "recording folder")->required();
  exportCmd->add_option("--annotator", opt->annotator, "whose labels")->required();
  exportCmd->add_option("--out", opt->file, "the JSON file to write")->required();
  common(exportCmd);
  auto* importCmd = cmd->add_subcommand("import", "Store the points of a `--labels` JSON as an annotator's labels of the set's images");
  importCmd->add_option("NAME", opt->name, "label set")->required();
  importCmd->add_option("SEQ", opt->sequence, "recording folder")->required();
  importCmd->add_option("FILE", opt->file, "the JSON file")->required()->check(CLI::ExistingFile);
  importCmd->add_option("--annotator", opt->annotator, "whose labels they are")->required();
  common(importCmd);
  auto* agreeCmd = cmd->add_subcommand("agreement", "Mean pixel distance between two annotators' labels of the same images");
  agreeCmd->add_option("NAME", opt->name, "label set")->required();
  agreeCmd->add_option("--annotators", opt->annotators, "the two annotators")->required()->expected(2);
  common(agreeCmd);
  return [cmd, opt] { return runLabels(cmd, *opt); };
}

}  // namespace hocap::cli
