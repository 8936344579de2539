#include "pipeline/slurm_output.h"

#include <algorithm>
#include <cctype>
#include <sstream>

namespace hocap::pipeline {

std::vector<int> expandArrayTasks(std::string text) {
  std::vector<int> out;
  if (!text.empty() && text.front() == '[') text = text.substr(1, text.find(']') - 1);
  text = text.substr(0, text.find('%'));
  std::stringstream parts(text);
  for (std::string part; std::getline(parts, part, ',');) {
    if (part.empty()) continue;
    const auto dash = part.find('-');
    try {
      const int a = std::stoi(part.substr(0, dash));
      const int b = dash == std::string::npos ? a : std::stoi(part.substr(dash + 1));
      for (int k = a; k <= b; ++k) out.push_back(k);
    } catch (const std::exception&) {
      // Not a task list (a state squeue could not resolve): no tasks from it.
    }
  }
  return out;
}

std::optional<std::string> parsableJobId(const std::string& out) {
  std::istringstream lines(out);
  std::optional<std::string> id;
  for (std::string line; std::getline(lines, line);) {
    const std::string head = line.substr(0, line.find(';'));
    if (!head.empty() && std::all_of(head.begin(), head.end(), [](unsigned char c) { return std::isdigit(c); })) id = head;
  }
  return id;
}

std::map<std::string, std::map<int, std::string>> queuedTasks(const std::string& squeueOut, const std::set<std::string>& jobs) {
  std::map<std::string, std::map<int, std::string>> queued;
  std::istringstream lines(squeueOut);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream w(line);
    std::string id, state;
    if (!(w >> id >> state)) continue;
    const auto us = id.find('_');
    const std::string job = id.substr(0, us);
    if (!jobs.count(job)) continue;
    for (int k : us == std::string::npos ? std::vector<int>{0} : expandArrayTasks(id.substr(us + 1))) queued[job][k] = state;
  }
  return queued;
}

}  // namespace hocap::pipeline
