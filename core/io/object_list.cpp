#include "io/object_list.h"

#include <sstream>
#include <stdexcept>

#include "io/object_list_data.h"

namespace hocap::io {

std::vector<ObjectClass> parseObjectClassesTsv(const std::string& text) {
  std::vector<ObjectClass> out;
  std::istringstream in(text);
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (header) {
      header = false;
      if (line.rfind("id\t", 0) == 0) continue;
    }
    const auto tab = line.find('\t');
    if (tab == std::string::npos) throw std::invalid_argument("object list line without a tab: '" + line + "'");
    out.push_back({line.substr(0, tab), line.substr(tab + 1)});
  }
  return out;
}

const std::vector<ObjectClass>& hocapObjectClasses() {
  static const std::vector<ObjectClass> classes = parseObjectClassesTsv(kHocapObjectsTsv);
  return classes;
}

std::optional<int> hocapClassIndex(const std::string& id) {
  const auto& c = hocapObjectClasses();
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c[i].id == id) return static_cast<int>(i);
  return std::nullopt;
}

std::optional<std::string> hocapObjectName(const std::string& id) {
  if (auto i = hocapClassIndex(id)) return hocapObjectClasses()[static_cast<std::size_t>(*i)].name;
  return std::nullopt;
}

}  // namespace hocap::io
