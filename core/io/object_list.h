#pragma once
// HO-Cap's 64 objects and the two hand classes (resources/hocap-objects.tsv, compiled in).
// obj_class_inds of the label files index this list; the object registry is seeded from it.
#include <optional>
#include <string>
#include <vector>

namespace hocap::io {

struct ObjectClass {
  std::string id;    // G01_1 ... G22_4, RIGHT_HAND, LEFT_HAND
  std::string name;  // fruit_snacks ...; names repeat across ids
};

const std::vector<ObjectClass>& hocapObjectClasses();
std::optional<int> hocapClassIndex(const std::string& id);
std::optional<std::string> hocapObjectName(const std::string& id);

// Parses the TSV text (header "id\tname"); exposed for the registry's import of user lists.
std::vector<ObjectClass> parseObjectClassesTsv(const std::string& text);

}  // namespace hocap::io
