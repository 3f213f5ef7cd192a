#include "vibrheo/fem/solver_messages.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <regex>
#include <sstream>

#include <deal.II/base/exceptions.h>

namespace vibrheo::fem {

StderrCapture::StderrCapture() {
  std::fflush(stderr);
  file_ = std::tmpfile();
  if (!file_) return;  // no capture possible: messages go to stderr as before
  saved_fd_ = ::dup(STDERR_FILENO);
  if (saved_fd_ < 0 || ::dup2(::fileno(file_), STDERR_FILENO) < 0) {
    if (saved_fd_ >= 0) ::close(saved_fd_);
    saved_fd_ = -1;
    std::fclose(file_);
    file_ = nullptr;
  }
}

StderrCapture::~StderrCapture() {
  // Only restore the descriptor here (no parsing, nothing that can throw): reached when finish() was not.
  if (!file_) return;
  restore_descriptor();
  std::fclose(file_);
}

void StderrCapture::restore_descriptor() {
  std::fflush(stderr);
  ::dup2(saved_fd_, STDERR_FILENO);
  ::close(saved_fd_);
  saved_fd_ = -1;
}

std::vector<std::string> StderrCapture::finish() {
  if (!file_) return {};
  restore_descriptor();
  std::string text;
  std::rewind(file_);
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, file_)) > 0;) text.append(buffer, n);
  std::fclose(file_);
  file_ = nullptr;
  std::string other;
  std::vector<std::string> messages;
  try {
    messages = split_sundials_messages(text, other);
  } catch (const std::exception&) {  // the text goes back to stderr unparsed rather than being lost
    other = text;
  }
  if (!other.empty()) std::fputs(other.c_str(), stderr);
  return messages;
}

std::vector<std::string> split_sundials_messages(const std::string& text, std::string& other) {
  // SUNDIALS' default error handler prints "\n[MODULE KIND]  function\n  message\n\n".
  static const std::regex block(R"(\n?\[([A-Z0-9_]+) (WARNING|ERROR)\]\s+(\w+)\n\s*((?:[^\n]|\n(?!\n|\[))*)\n*)");
  std::vector<std::string> messages;
  std::size_t last = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), block); it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    other += text.substr(last, static_cast<std::size_t>(m.position()) - last);
    last = static_cast<std::size_t>(m.position() + m.length());
    std::string body = m[4].str();
    body = std::regex_replace(body, std::regex(R"(\s*\n\s*)"), " ");
    // "Warning: at t = ..." repeats the block's kind: keep the substance.
    body = std::regex_replace(body, std::regex(R"(^(Warning|Error):\s*)"), "");
    messages.push_back(m[1].str() + " " + m[2].str() + " " + m[3].str() + ": " + body);
  }
  other += text.substr(last);
  if (other.find_first_not_of(" \n\t") == std::string::npos) other.clear();
  return messages;
}

std::vector<std::string> condense_solver_messages(const std::vector<std::string>& messages) {
  static const std::regex number(R"([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)");
  static const std::regex at_t(R"(\b[aA]t t = ([-+0-9.eE]+|[-+]?nan|[-+]?inf),?\s*)");
  // A caller's label before the SUNDIALS header ("2.5 % law draw: IDASLS WARNING ...") is part of the group:
  // only the numbers after the header are blanked.
  static const std::regex header(R"([A-Z0-9_]+ (WARNING|ERROR) \w+: )");
  struct Group {
    std::string key, first;
    std::size_t count = 0;
    double t_lo = 0.0, t_hi = 0.0;
    bool has_t = false;
  };
  std::vector<Group> groups;
  for (const auto& m : messages) {
    std::smatch h;
    const std::size_t split = std::regex_search(m, h, header) ? static_cast<std::size_t>(h.position()) : 0;
    const auto key = m.substr(0, split) + std::regex_replace(m.substr(split), number, "#");
    auto it = std::find_if(groups.begin(), groups.end(), [&](const Group& g) { return g.key == key; });
    if (it == groups.end()) {
      groups.push_back({key, m});
      it = groups.end() - 1;
    }
    ++it->count;
    std::smatch t;
    if (std::regex_search(m, t, at_t)) {
      const std::string text = t[1].str();
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (end == text.c_str() || !std::isfinite(v)) continue;
      it->t_lo = it->has_t ? std::min(it->t_lo, v) : v;
      it->t_hi = it->has_t ? std::max(it->t_hi, v) : v;
      it->has_t = true;
    }
  }
  std::vector<std::string> out;
  for (const auto& g : groups) {
    if (g.count == 1) {
      out.push_back(g.first);
      continue;
    }
    // The head is everything up to the SUNDIALS function name's colon (the caller's label included).
    std::smatch h;
    std::size_t colon = g.first.find(": ");
    if (std::regex_search(g.first, h, header)) colon = static_cast<std::size_t>(h.position() + h.length()) - 2;
    const std::string head = g.first.substr(0, colon);
    std::string body = colon == std::string::npos ? std::string() : g.first.substr(colon + 2);
    // "at t = X, " goes (the range says it); "At t = X and h = ..." keeps its sentence.
    static const std::regex at_t_clause(R"(\b[aA]t t = ([-+0-9.eE]+|[-+]?nan|[-+]?inf),\s*)");
    body = std::regex_replace(body, at_t_clause, "");
    char range[96] = "";
    if (g.has_t) std::snprintf(range, sizeof range, " (t = %.4g - %.4g)", g.t_lo, g.t_hi);
    out.push_back(std::to_string(g.count) + " x " + head + range + ": " + body + " (first of them)");
  }
  return out;
}

std::string one_line_message(const std::exception& e) {
  std::string text;
  if (const auto* d = dynamic_cast<const dealii::ExceptionBase*>(&e)) {
    std::ostringstream info;
    d->print_info(info);
    text = info.str();
    if (text.find_first_not_of(" \t\r\n") == std::string::npos) text = d->get_exc_name();
  } else {
    text = e.what();
  }
  std::string out;
  bool space = false;
  for (const char c : text) {
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += c;
  }
  return out;
}

}  // namespace vibrheo::fem
