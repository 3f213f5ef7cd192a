#pragma once
/// \file law_file.hpp
/// The law file: every parameter of the vibration-weakening law in one JSON
/// document (format "vibrheo-law", version 2; version 1, the paper's form only, still loads; docs/law-file.md documents
/// each key).
///
/// Reading is strict: malformed JSON is reported with its line and column, an
/// unknown or missing key and a value out of range are reported by their key path
/// (e.g. "amplitude.by_en[1].beta"), all as InputError.  Writing is atomic.

#include <string>

#include "vibrheo/rheology/vibration_law.hpp"

namespace vibrheo::rheology {

/// The law file's text for these parameters (pretty-printed JSON).
std::string to_law_json(const VibrationLawParameters& parameters);
/// Parses and validates a law file's text; `origin` (a path) prefixes error messages.
VibrationLawParameters parse_law_json(const std::string& text, const std::string& origin = "law file");
/// Reads and validates a law file.
VibrationLawParameters read_law_file(const std::string& path);
/// Sets the parameter named by its law-file key (the names of "calibration.parameters": "mu_s0",
/// "rate.b", "rate.a", "rate.mu_2", "rate.I_0", "gates.Gamma_on", "gates.Gamma_full", "gates.V2_on",
/// "gates.V2_full", "gates.f_tilde_full", "gates.f_tilde_off", "gates.f_tilde_e_n_slope", "gates.Gamma_shift",
/// "gates.f_tilde_shift", "mu_s0_pressure.p_tilde_c",
/// "mu_s0_pressure.exponent", "rate.I_fade", "rate.fade_exponent", "amplitude.by_en[i].beta",
/// "amplitude.by_en[i].A2_over_p_half", "amplitude.by_en[i].beta_slope"); throws InputError
/// naming the key when there is no such parameter. Does not validate the result.
void set_law_parameter(VibrationLawParameters& parameters, const std::string& key, double value);
/// The value of the parameter named by its law-file key (the keys of set_law_parameter); InputError if none.
double law_parameter(const VibrationLawParameters& parameters, const std::string& key);
/// Writes a law file atomically (a temporary file in the same folder, then rename).
void write_law_file(const std::string& path, const VibrationLawParameters& parameters);

/// The library's default law: the project's reference calibration, fitted by `vibrheo fit` from the DEM
/// dataset data/reference-dataset.h5 and built into the library from data/reference-law.json
/// (docs/calibration.md compares it with VibrationLawParameters::paper_figures()).
VibrationLawParameters default_law();

/// A law as a scene or the command line names it: "" or "builtin:calibrated" is default_law(),
/// "builtin:paper-figures" is VibrationLawParameters::paper_figures(), anything else a law file's path.
/// An unknown "builtin:" name is an InputError that lists the built-in names.
VibrationLawParameters load_law(const std::string& spec);
/// Whether `spec` names a built-in law (starts with "builtin:") rather than a file.
bool names_builtin_law(const std::string& spec);
/// Where load_law(spec) takes its law from, for reports: the path, or e.g.
/// "built-in \"calibrated\" (data/reference-law.json, the default)".
std::string law_origin(const std::string& spec);

}  // namespace vibrheo::rheology
