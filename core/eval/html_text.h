#pragma once
// Text put into the HTML reports (hocap eval --report, hocap qa --report): paths and details
// come from files others wrote, so every one is escaped, attributes included.
#include <string>

namespace hocap::eval {

std::string htmlEscape(const std::string& text);

}  // namespace hocap::eval
