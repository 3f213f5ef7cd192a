// `vibrheo law`: print, check or export the law file in use, or evaluate it at given states.

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <array>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "inputs.hpp"
#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/law_file.hpp"
#include "vibrheo/rheology/vibration_law.hpp"

namespace vibrheo::app {
namespace {

// The columns of an --eval file: the law's inputs, I optional (without it, the full law's mu is not written).
constexpr const char* eval_inputs[] = {"Gamma", "f_tilde", "A_tilde", "p_tilde", "e_n"};

struct EvalPoints {
  std::vector<std::array<double, 5>> states;  // in eval_inputs' order
  std::vector<double> I;                      // empty when the file has no I column
};

// Reads a CSV with a header naming the columns (any order; Gamma, f_tilde, A_tilde, p_tilde, e_n required, I
// optional); every value a finite number, else an InputError naming the file, line and column.
EvalPoints read_eval_points(const std::string& path) {
  std::istringstream in(rheology::read_text_file("eval", path, "CSV of law inputs"));
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream s(l);
    for (std::string c; std::getline(s, c, ',');) cells.push_back(c);
    return cells;
  };
  if (!std::getline(in, line)) throw rheology::InputError("eval", path + ": empty; allowed: a CSV with a header");
  const auto header = split(line);
  std::array<int, 5> column{-1, -1, -1, -1, -1};
  int I_column = -1;
  for (int c = 0; c < static_cast<int>(header.size()); ++c) {
    for (int k = 0; k < 5; ++k)
      if (header[c] == eval_inputs[k]) column[k] = c;
    if (header[c] == "I") I_column = c;
  }
  for (int k = 0; k < 5; ++k)
    if (column[k] < 0)
      throw rheology::InputError("eval", path + ":1: no column '" + eval_inputs[k] +
                                             "'; allowed: a header with Gamma, f_tilde, A_tilde, p_tilde, e_n and "
                                             "optionally I");
  EvalPoints points;
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    if (line.empty()) continue;
    const auto cells = split(line);
    auto value = [&](int c) {
      const std::string where = path + ":" + std::to_string(line_no);
      if (c >= static_cast<int>(cells.size()))
        throw rheology::InputError("eval", where + ": " + std::to_string(cells.size()) + " values, the header has " +
                                               std::to_string(header.size()));
      return parse_number("eval (" + where + ", column " + header[c] + ")", cells[c]);
    };
    std::array<double, 5> s{};
    for (int k = 0; k < 5; ++k) s[k] = value(column[k]);
    points.states.push_back(s);
    if (I_column >= 0) points.I.push_back(value(I_column));
  }
  return points;
}

// One row per state: the inputs, then mu_s0(p_tilde), (A_tilde*)^2, the amplitude sigmoid S, w = mu_s/mu_s0, mu_s
// and (with I) the full law's mu, each from the library's VibrationLaw; a state the law refuses (p_tilde <= 0, say) is an InputError.
std::string evaluate(const rheology::VibrationLaw& law, const EvalPoints& points) {
  std::string out = "Gamma,f_tilde,A_tilde,p_tilde,e_n";
  out += points.I.empty() ? "" : ",I";
  out += ",mu_s0,A_star_squared,S,w,mu_s";
  out += points.I.empty() ? "\n" : ",mu\n";
  for (std::size_t i = 0; i < points.states.size(); ++i) {
    const auto& v = points.states[i];
    const rheology::VibrationState s{v[0], v[1], v[2], v[3], v[4]};
    if (!(s.p_tilde > 0.0) || !(s.e_n > 0.0 && s.e_n <= 1.0) || s.Gamma < 0.0 || s.f_tilde < 0.0 || s.A_tilde < 0.0)
      throw rheology::InputError("eval", "row " + std::to_string(i + 1) + ": allowed: p_tilde > 0, e_n in (0, 1], "
                                         "Gamma, f_tilde, A_tilde >= 0");
    out += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}", s.Gamma, s.f_tilde, s.A_tilde, s.p_tilde, s.e_n);
    if (!points.I.empty()) out += fmt::format(",{:.17g}", points.I[i]);
    out += fmt::format(",{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}", law.static_friction(s.p_tilde),
                       law.A_tilde_star_squared(s.p_tilde, s.e_n), law.amplitude_sigmoid(s.A_tilde, s.p_tilde, s.e_n),
                       law.weakening(s).value, law.mu_s(s).value);
    out += points.I.empty() ? "\n" : fmt::format(",{:.17g}\n", law.mu(points.I[i], s).value);
  }
  return out;
}

class LawCommand final : public Command {
public:
  explicit LawCommand(CLI::App& app) {
    sub_ = app.add_subcommand("law", "Print (or write) the vibration-weakening law file in use, after validating it, "
                                     "or evaluate it at the states of a CSV file (--eval)");
    sub_->add_option("--law", law_path_, "Law file to read and check, or builtin:calibrated (the default: the reference calibration) or "
                    "builtin:paper-figures");
    sub_->add_option("--out", out_path_, "Write the law file (or, with --eval, the values) here (atomically) instead of printing it");
    sub_->add_option("--eval", eval_path_,
                     "CSV of states (header: Gamma, f_tilde, A_tilde, p_tilde, e_n, optionally I): write each with the "
                     "law's mu_s0, A_star_squared, S, w, mu_s (and mu with I), the library's own evaluation");
  }
  bool selected() const override { return sub_->parsed(); }
  int run() override {
    const auto parameters = rheology::load_law(law_path_);
    if (!eval_path_.empty()) {
      const std::string values = evaluate(rheology::VibrationLaw(parameters), read_eval_points(eval_path_));
      if (out_path_.empty())
        fmt::print("{}", values);
      else
        rheology::write_file_atomically(out_path_, values);
      return 0;
    }
    if (out_path_.empty()) {
      fmt::print("{}", rheology::to_law_json(parameters));
    } else {
      rheology::write_law_file(out_path_, parameters);
      fmt::print(stderr, "wrote law \"{}\" to {}\n", parameters.label, out_path_);
    }
    return 0;
  }

private:
  CLI::App* sub_ = nullptr;
  std::string law_path_, out_path_, eval_path_;
};

}  // namespace

std::unique_ptr<Command> make_law_command(CLI::App& app) { return std::make_unique<LawCommand>(app); }

}  // namespace vibrheo::app
