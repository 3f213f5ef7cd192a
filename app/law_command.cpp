// `vibrheo law`: print, check or export the law file in use, or evaluate it at given states.

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <cmath>
#include <string>
#include <vector>

#include "commands.hpp"
#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/law_file.hpp"
#include "vibrheo/rheology/numeric_csv.hpp"
#include "vibrheo/rheology/vibration_law.hpp"

namespace vibrheo::app {
namespace {

struct EvalPoints {
  std::vector<rheology::VibrationState> states;
  std::vector<double> I;  // empty when the file has no I column
};

// The states of an --eval file (rheology::read_numeric_csv: a header naming the columns in any order, then finite
// numbers). Columns: Gamma, p_tilde, e_n; A_tilde or A2_over_p (A_tilde = (A2_over_p p_tilde)^(1/2)); f_tilde, or
// without it f_tilde = (Gamma p_tilde/A_tilde)^(1/2) from the others (the paper's phase-diagram axes); I optional.
// Each state is checked as the law's inputs are (p_tilde > 0, e_n in (0, 1], the rest >= 0), naming file:line.
EvalPoints read_eval_points(const std::string& path) {
  rheology::NumericCsvOptions options;
  options.what = "CSV of law inputs";
  options.expected_header = "(Gamma, p_tilde, e_n, A_tilde or A2_over_p, optionally f_tilde and I)";
  options.check_header = [](const rheology::NumericCsv& csv) {
    auto refuse = [&](const std::string& why) {
      throw rheology::InputError("eval", csv.path + ":" + std::to_string(csv.header_line) + ": " + why +
                                             "; allowed: a header with Gamma, p_tilde, e_n, A_tilde or A2_over_p, "
                                             "optionally f_tilde (else derived from Gamma) and I");
    };
    for (const char* name : {"Gamma", "p_tilde", "e_n"})
      if (csv.column(name) < 0) refuse(std::string("no column '") + name + "'");
    if ((csv.column("A_tilde") < 0) == (csv.column("A2_over_p") < 0)) refuse("exactly one of the columns 'A_tilde' and 'A2_over_p'");
  };
  const auto csv = rheology::read_numeric_csv("eval", path, options);
  const int Gamma = csv.column("Gamma"), p_tilde = csv.column("p_tilde"), e_n = csv.column("e_n"),
            A_tilde = csv.column("A_tilde"), A2_over_p = csv.column("A2_over_p"), f_tilde = csv.column("f_tilde"),
            I = csv.column("I");
  EvalPoints points;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const auto& v = csv.rows[r];
    const std::string where = "eval (" + csv.where(r) + ")";
    rheology::VibrationState s;
    s.Gamma = v[Gamma];
    s.p_tilde = v[p_tilde];
    s.e_n = v[e_n];
    rheology::require_non_negative(where + " Gamma", s.Gamma);
    rheology::require_positive(where + " p_tilde", s.p_tilde);
    rheology::require_restitution(where + " e_n", s.e_n);
    if (A_tilde >= 0) {
      s.A_tilde = v[A_tilde];
    } else {
      rheology::require_non_negative(where + " A2_over_p", v[A2_over_p]);
      s.A_tilde = rheology::A_tilde_from_A2_over_p(v[A2_over_p], s.p_tilde);
    }
    rheology::require_non_negative(where + " A_tilde", s.A_tilde);
    if (f_tilde >= 0)
      s.f_tilde = v[f_tilde];
    else
      s.f_tilde = s.A_tilde > 0.0 ? rheology::f_tilde_from_groups(s.Gamma, s.A_tilde, s.p_tilde) : 0.0;
    rheology::require_non_negative(where + " f_tilde", s.f_tilde);
    points.states.push_back(s);
    if (I >= 0) {
      rheology::require_non_negative(where + " I", v[I]);
      points.I.push_back(v[I]);
    }
  }
  return points;
}

// One row per state: the inputs, then mu_s0(p_tilde), (A_tilde*)^2, the amplitude sigmoid S, w = mu_s/mu_s0, mu_s,
// Melosh's ratio (A_tilde Gamma/p_tilde)^(1/2) (the classic criterion beside the law) and (with I) the full law's mu, each from the library's VibrationLaw; a state the law refuses (p_tilde <= 0, say) is an InputError.
std::string evaluate(const rheology::VibrationLaw& law, const EvalPoints& points) {
  std::string out = "Gamma,f_tilde,A_tilde,p_tilde,e_n";
  out += points.I.empty() ? "" : ",I";
  out += ",mu_s0,A_star_squared,S,w,mu_s,melosh_ratio";
  out += points.I.empty() ? "\n" : ",mu\n";
  for (std::size_t i = 0; i < points.states.size(); ++i) {
    const auto& s = points.states[i];
    out += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}", s.Gamma, s.f_tilde, s.A_tilde, s.p_tilde, s.e_n);
    if (!points.I.empty()) out += fmt::format(",{:.17g}", points.I[i]);
    out += fmt::format(",{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}", law.static_friction(s.p_tilde),
                       law.A_tilde_star_squared(s.p_tilde, s.e_n), law.amplitude_sigmoid(s.A_tilde, s.p_tilde, s.e_n),
                       law.weakening(s).value, law.mu_s(s).value, rheology::melosh_ratio(s.A_tilde, s.Gamma, s.p_tilde));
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
                     "CSV of states (header: Gamma, f_tilde, A_tilde, p_tilde, e_n, optionally I; A2_over_p may replace A_tilde, "
                     "and f_tilde may be left out, then derived from Gamma): write each with the "
                     "law's mu_s0, A_star_squared, S, w, mu_s, Melosh's ratio (and mu with I), the library's own evaluation");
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
