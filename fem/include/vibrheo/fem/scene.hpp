#pragma once
/// \file scene.hpp
/// The scene file of `vibrheo fem` (TOML; docs/fem.md lists every key): geometry, material, loading,
/// shaking, the law file, numerics and an optional analytic reference. Reading is strict: malformed TOML,
/// an unknown key, a value of the wrong type or out of range is an InputError naming the key and its line.

#include <optional>
#include <string>

#include "vibrheo/fem/flow_2d.hpp"
#include "vibrheo/fem/layer_1d.hpp"
#include "vibrheo/rheology/temperature_law.hpp"
#include "vibrheo/rheology/vibration_law.hpp"

namespace vibrheo::fem {

struct Scene {
  std::string path;
  std::string kind = "layer";        ///< geometry.kind: layer (1D), strip, slope, mesh (2D)
  Layer1DScene layer;                ///< the scene's numbers (for every kind: material, loading, shaking)
  Flow2DScene flow;                  ///< the 2D solver's scene (strip, slope, mesh)
  std::string law_file;              ///< law.file: a path, "builtin:NAME", or "" (the library's default law)
  std::string law_form = "gated";    ///< law.form: "gated" or "temperature" (the file's own form when not given)
  std::string reference = "none";    ///< reference.solution: "none" | "bagnold" | "plane_shear"
  bool two_dimensional() const { return kind != "layer"; }
};

/// Reads and validates a scene file.
Scene read_scene_file(const std::string& path);
/// Parses a scene from TOML text; `origin` names it in messages.
Scene parse_scene(const std::string& text, const std::string& origin);
/// The law the scene names (rheology::load_law of law.file: its file, a built-in law, or the default).
rheology::VibrationLawParameters scene_law(const Scene& scene);
/// The scene's temperature law (law.form = "temperature"; InputError naming law.form otherwise).
rheology::TemperatureLawParameters scene_temperature_law(const Scene& scene);

/// Writes DIR/profiles.csv, DIR/history.csv and DIR/solution.pvd with one VTU per output time, each
/// atomically; returns the files written.
std::vector<std::string> write_layer_outputs(const Layer1D& layer, const Layer1DResult& result, const std::string& dir);

}  // namespace vibrheo::fem
