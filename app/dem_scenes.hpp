#pragma once
// The scenes of `vibrheo dem run` beyond the shear cell, and what every scene's run shares.

#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "inputs.hpp"
#include "vibrheo/dem/incline.hpp"
#include "vibrheo/rheology/file_lock.hpp"

namespace vibrheo::app {

/// Takes the lock OUT.lock, so that two runs never write one OUT; nullptr without an OUT. InputError
/// ("out") when another process holds it.
std::unique_ptr<rheology::FileLock> lock_output(const std::optional<std::string>& out);

/// The flags of `dem run --scene incline` (registered by the dem run command on its subcommand).
void add_incline_inputs(CLI::App& sub, InputSet& inputs);
/// The flags only the incline takes (a shear-cell run refuses them when given).
const char* const* incline_only_inputs();

/// A fitted decay of a profile as JSON (dem profile, and the incline's analysis).
nlohmann::ordered_json decay_json(const dem::ExponentialDecay& d);

/// The profile analysis of a layer as JSON: profile_shape, T_decay, T_inst_decay (dem run and dem profile).
nlohmann::ordered_json analysis_json(const dem::InclineProfileAnalysis& a);

/// `vibrheo dem run --scene incline`, from resolved inputs: runs the layer (resuming OUT.checkpoint with
/// `resume`), writes the JSON record OUT atomically, prints the summary (as JSON with `json`).
int run_incline(const InputSet& inputs, bool resume, bool json);

}  // namespace vibrheo::app
