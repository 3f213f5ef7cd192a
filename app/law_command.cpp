// `vibrheo law`: print, check or export the law file in use.

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include "commands.hpp"
#include "vibrheo/rheology/law_file.hpp"

namespace vibrheo::app {
namespace {

class LawCommand final : public Command {
public:
  explicit LawCommand(CLI::App& app) {
    sub_ = app.add_subcommand("law", "Print (or write) the vibration-weakening law file in use, after validating it");
    sub_->add_option("--law", law_path_, "Law file to read and check, or builtin:calibrated (the default: the reference calibration) or "
                    "builtin:paper-figures");
    sub_->add_option("--out", out_path_, "Write the law file here (atomically) instead of printing it");
  }
  bool selected() const override { return sub_->parsed(); }
  int run() override {
    const auto parameters = rheology::load_law(law_path_);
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
  std::string law_path_, out_path_;
};

}  // namespace

std::unique_ptr<Command> make_law_command(CLI::App& app) { return std::make_unique<LawCommand>(app); }

}  // namespace vibrheo::app
