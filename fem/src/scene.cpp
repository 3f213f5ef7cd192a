#include "vibrheo/fem/scene.hpp"
#include "vibrheo/rheology/toml_table.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/law_file.hpp"

namespace vibrheo::fem {

using rheology::InputError;

using rheology::parse_toml;
using rheology::TomlTable;

namespace {

// [geometry]: the scene's kind and its dimensions (a mesh file relative to the scene's folder).
void read_geometry(const toml::table& root, const std::string& origin, Scene& scene) {
  auto& s = scene.layer;
  auto& f = scene.flow;
  const auto geometry = TomlTable::in(root, "geometry", origin);
  geometry.read("kind", scene.kind);
  const bool layer = scene.kind == "layer";
  if (scene.kind == "layer") {
    geometry.allow({"kind", "thickness", "angle_deg"});
  } else if (scene.kind == "strip") {
    geometry.allow({"kind", "thickness", "length", "angle_deg"});
    f.geometry = Flow2DGeometry::strip;
  } else if (scene.kind == "slope") {
    geometry.allow({"kind", "height", "base_width", "crest_width"});
    f.geometry = Flow2DGeometry::slope;
  } else if (scene.kind == "mesh") {
    geometry.allow({"kind", "file"});
    f.geometry = Flow2DGeometry::mesh_file;
  } else {
    throw InputError("geometry.kind", geometry.where("kind") + ": got '" + scene.kind +
                                          "'; allowed: layer (1D depth-resolved), strip (2D periodic strip), slope "
                                          "(2D slope cross-section), mesh (2D, a Gmsh file)");
  }
  if (layer || scene.kind == "strip") {
    if (!geometry.has("thickness")) throw InputError("geometry.thickness", origin + ": missing (the layer's thickness in m)");
    geometry.read("thickness", s.thickness);
    double angle_deg = 0.0;
    geometry.read("angle_deg", angle_deg);
    s.angle = angle_deg * M_PI / 180.0;
    f.thickness = s.thickness;
    f.angle = s.angle;
    geometry.read("length", f.length);
  }
  if (scene.kind == "slope") {
    for (const char* key : {"height", "base_width", "crest_width"})
      if (!geometry.has(key)) throw InputError(std::string("geometry.") + key, origin + ": missing (m)");
    geometry.read("height", f.height);
    geometry.read("base_width", f.base_width);
    geometry.read("crest_width", f.crest_width);
  }
  if (scene.kind == "mesh") {
    if (!geometry.has("file")) throw InputError("geometry.file", origin + ": missing (a Gmsh .msh file)");
    geometry.read("file", f.mesh_file);
    if (std::filesystem::path(f.mesh_file).is_relative())
      f.mesh_file = (std::filesystem::path(origin).parent_path() / f.mesh_file).string();
  }
}

// [material]: the grains.
void read_material(const toml::table& root, const std::string& origin, Scene& scene) {
  auto& s = scene.layer;
  const auto material = TomlTable::in(root, "material", origin);
  material.allow({"d", "rho_s", "phi", "E", "e_n"});
  material.read("d", s.material.d);
  material.read("rho_s", s.material.rho_s);
  material.read("phi", s.material.phi);
  material.read("E", s.material.E);
  material.read("e_n", s.material.e_n);
}

// [loading]: what drives the flow.
void read_loading(const toml::table& root, const std::string& origin, Scene& scene) {
  auto& s = scene.layer;
  auto& f = scene.flow;
  const bool layer = scene.kind == "layer";
  const auto loading = TomlTable::in(root, "loading", origin);
  loading.allow({"drive", "gravity", "sigma_top", "top_stress", "top_velocity"});
  std::string drive = "gravity";
  loading.read("drive", drive);
  loading.read("gravity", s.gravity);
  loading.read("sigma_top", s.sigma_top);
  if (drive == "gravity") {
    s.drive = LayerDrive::gravity;
  } else if (drive == "top_stress") {
    s.drive = LayerDrive::top_stress;
    if (!loading.has("top_stress")) throw InputError("loading.top_stress", origin + ": drive = top_stress needs it (Pa)");
    loading.read("top_stress", s.top_value);
  } else if (drive == "top_velocity" && layer) {
    s.drive = LayerDrive::top_velocity;
    if (!loading.has("top_velocity"))
      throw InputError("loading.top_velocity", origin + ": drive = top_velocity needs it (m/s)");
    loading.read("top_velocity", s.top_value);
  } else {
    throw InputError("loading.drive", loading.where("drive") + ": got '" + drive + "'; allowed: gravity, top_stress" +
                                          (layer ? ", top_velocity" : " (top_velocity is a 1D layer drive)"));
  }
  if (!layer && s.drive == LayerDrive::top_stress && scene.kind != "strip")
    throw InputError("loading.drive", loading.where("drive") + ": top_stress drives the strip's top; a slope is "
                                                                   "driven by gravity");
  f.gravity = s.gravity;
  f.sigma_top = s.sigma_top;
  f.top_shear = s.drive == LayerDrive::top_stress ? s.top_value : 0.0;
}

// [shaking]: A and f over a window, or a ground-motion record.
void read_shaking(const toml::table& root, const std::string& origin, Scene& scene) {
  auto& s = scene.layer;
  const auto shaking = TomlTable::in(root, "shaking", origin);
  shaking.allow({"A", "f", "start", "end", "attenuation_length", "file"});
  shaking.read("A", s.shaking.A);
  shaking.read("f", s.shaking.f);
  shaking.read("start", s.shaking.t_start);
  shaking.read("end", s.shaking.t_end);
  shaking.read("attenuation_length", s.shaking.attenuation_length);
  if (shaking.has("file")) {
    for (const char* key : {"A", "f", "start", "end"})
      if (shaking.has(key))
        throw InputError(std::string("shaking.") + key, shaking.where(key) +
                                                          ": give either a record (shaking.file) or A, f, start, end");
    std::string file;
    shaking.read("file", file);
    if (std::filesystem::path(file).is_relative()) file = (std::filesystem::path(origin).parent_path() / file).string();
    read_ground_motion_record(file, "shaking.file", s.shaking);
  }
}

// [law]: the law's form and its file (relative to the scene's folder), or a built-in gated law. A temperature law
// needs its file; a form that contradicts the file's own is refused by name.
void read_law(const toml::table& root, const std::string& origin, Scene& scene) {
  const auto law = TomlTable::in(root, "law", origin);
  law.allow({"file", "form"});
  law.read("file", scene.law_file);
  const bool form_given = law.has("form");
  law.read("form", scene.law_form);
  if (scene.law_form != "gated" && scene.law_form != "temperature")
    throw InputError("law.form", law.where("form") + ": got '" + scene.law_form +
                                     "'; allowed: gated (the vibration-weakening law), temperature (mu(I, Theta) with a "
                                     "temperature field)");
  if (!scene.law_file.empty() && !rheology::names_builtin_law(scene.law_file) &&
      std::filesystem::path(scene.law_file).is_relative())
    scene.law_file = (std::filesystem::path(origin).parent_path() / scene.law_file).string();
  const bool file = !scene.law_file.empty() && !rheology::names_builtin_law(scene.law_file);
  if (scene.law_form == "temperature" && !file && !scene.law_file.empty() && scene.law_file != "builtin:temperature")
    throw InputError("law.file", law.where("file") + ": got '" + scene.law_file +
                                     "' with form = \"temperature\"; allowed: builtin:temperature (the reference "
                                     "calibration, the default for this form) or a temperature law file's path");
  if (!form_given && scene.law_file == "builtin:temperature") scene.law_form = "temperature";
  if (scene.law_form == "gated" && scene.law_file == "builtin:temperature")
    throw InputError("law.form", law.where("form") + ": got 'gated' with the built-in temperature law");
  if (file) {
    const std::string kind =
        rheology::law_file_kind(rheology::read_text_file("law.file", scene.law_file, "law file (JSON)"), scene.law_file);
    if (form_given && kind != scene.law_form)
      throw InputError("law.form", law.where("form") + ": got '" + scene.law_form + "', but " + scene.law_file +
                                       " holds a " + kind + " law");
    scene.law_form = kind;
  }
}

// [numerics]: the solver's settings (the 1D layer's, or the 2D flow's).
void read_numerics(const toml::table& root, const std::string& origin, Scene& scene) {
  auto& s = scene.layer;
  auto& f = scene.flow;
  const bool layer = scene.kind == "layer";
  const auto numerics = TomlTable::in(root, "numerics", origin);
  if (layer)
    numerics.allow({"degree", "cells", "grading", "steady", "t_end", "output_every", "initial_step",
                    "regularisation", "lambda", "eta_max", "alpha", "newton_tolerance", "max_newton_iterations",
                    "resolution_check"});
  else
    numerics.allow({"degree", "cells_x", "cells_y", "grading", "steady", "refinement_cycles", "refine_fraction",
                    "regularisation", "lambda", "eta_max", "alpha", "newton_tolerance", "max_newton_iterations",
                    "max_picard_iterations", "picard_switch", "resolution_check"});
  numerics.read("degree", s.degree);
  numerics.read("cells", s.cells);
  numerics.read("grading", s.grading);
  numerics.read("steady", s.steady);
  if (!layer && !s.steady)
    throw InputError("numerics.steady", numerics.where("steady") + ": the 2D solver is steady; time-dependent "
                                                                       "scenes run in 1D (kind = \"layer\")");
  numerics.read("t_end", s.t_end);
  numerics.read("output_every", s.output_every);
  numerics.read("initial_step", s.initial_step);
  std::string reg = "bercovier_engelman";
  numerics.read("regularisation", reg);
  s.regularisation.kind = Regularisation::kind_from_name(reg, "numerics.regularisation");
  numerics.read("lambda", s.regularisation.lambda);
  numerics.read("eta_max", s.regularisation.eta_max);
  numerics.read("alpha", s.regularisation.alpha);
  numerics.read("newton_tolerance", s.newton_tolerance);
  numerics.read("max_newton_iterations", s.max_newton_iterations);
  numerics.read("resolution_check", s.resolution_check);
  if (!layer) {
    f.degree = numerics.has("degree") ? s.degree : 2;
    numerics.read("cells_x", f.cells_x);
    numerics.read("cells_y", f.cells_y);
    f.grading = s.grading;
    numerics.read("refinement_cycles", f.refinement_cycles);
    numerics.read("refine_fraction", f.refine_fraction);
    f.regularisation = s.regularisation;
    f.newton_tolerance = numerics.has("newton_tolerance") ? s.newton_tolerance : f.newton_tolerance;
    f.max_newton_iterations = s.max_newton_iterations;
    numerics.read("max_picard_iterations", f.max_picard_iterations);
    numerics.read("picard_switch", f.picard_switch);
    f.resolution_check = s.resolution_check;
    f.material = s.material;
    f.shaking = s.shaking;
  }
}

// [reference]: an analytic solution to compare with, where the scene is one it describes.
void read_reference(const toml::table& root, const std::string& origin, Scene& scene) {
  auto& s = scene.layer;
  const bool layer = scene.kind == "layer";
  const auto reference = TomlTable::in(root, "reference", origin);
  reference.allow({"solution"});
  reference.read("solution", scene.reference);
  if (scene.reference != "none" && scene.reference != "bagnold" && scene.reference != "plane_shear")
    throw InputError("reference.solution", reference.where("solution") + ": got '" + scene.reference +
                                               "'; allowed: none, bagnold, plane_shear");
  if (!layer && scene.kind != "strip" && scene.reference != "none")
    throw InputError("reference.solution", reference.where("solution") +
                                               ": the analytic references are for the layer and the strip");
  if (scene.law_form == "temperature" && scene.reference != "none")
    throw InputError("reference.solution", reference.where("solution") +
                                               ": the analytic references are the gated law's (mu(I) without a "
                                               "temperature); allowed with the temperature law: none");
  if (scene.reference == "bagnold" &&
      (s.drive != LayerDrive::gravity || s.sigma_top != 0.0 || !s.steady || s.shaking.present()))
    throw InputError("reference.solution", origin +
                                               ": the Bagnold profile is the steady, unshaken, gravity-driven layer "
                                               "with a free surface (sigma_top = 0)");
  if (scene.reference == "plane_shear" &&
      (s.drive != LayerDrive::top_stress || s.angle != 0.0 || !s.steady || s.shaking.present()))
    throw InputError("reference.solution", origin +
                                               ": the plane-shear reference is the steady, unshaken, level (angle 0) "
                                               "layer driven by a top stress");
}

}  // namespace

Scene parse_scene(const std::string& text, const std::string& origin) {
  const toml::table root = parse_toml(text, origin, "scene");
  rheology::require_known_tables(root, {"geometry", "material", "loading", "shaking", "law", "numerics", "reference"},
                                 origin);
  Scene scene;
  scene.path = origin;
  auto& s = scene.layer;
  auto& f = scene.flow;

  read_geometry(root, origin, scene);
  read_material(root, origin, scene);
  read_loading(root, origin, scene);
  read_shaking(root, origin, scene);
  read_law(root, origin, scene);
  read_numerics(root, origin, scene);
  read_reference(root, origin, scene);
  const bool layer = scene.kind == "layer";
  if (layer)
    s.validate();
  else
    f.validate();
  return scene;
}

Scene read_scene_file(const std::string& path) {
  return parse_scene(rheology::read_text_file("config", path, "FEM scene file (TOML)"), path);
}

rheology::TemperatureLawParameters scene_temperature_law(const Scene& scene) {
  if (scene.law_form != "temperature")
    throw InputError("law.form", "the scene's law is the gated law, not a temperature law");
  return rheology::load_temperature_law(scene.law_file);
}

rheology::VibrationLawParameters scene_law(const Scene& scene) {
  return rheology::load_law(scene.law_file);
}

std::vector<std::string> write_layer_outputs(const Layer1D& layer, const Layer1DResult& result,
                                             const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> files;
  auto put = [&](const std::string& name, const std::ostringstream& content) {
    const std::string path = (std::filesystem::path(dir) / name).string();
    rheology::write_file_atomically(path, content);
    files.push_back(path);
  };
  {
    std::ostringstream o;
    o.precision(10);
    // A temperature law's layer adds its Theta (and mu_s_over_mu_s0 is then mu / mu_0(I, p_tilde)).
    const bool thermal = !result.snapshots.empty() && !result.snapshots.front().Theta.empty();
    o << "t_s,z_m,u_m_per_s,gamma_dot_per_s,tau_Pa,p_Pa,mu,I,Gamma,A2_over_p,f_tilde,mu_s_over_mu_s0,well_posedness_C"
      << (thermal ? ",Theta\n" : "\n");
    for (const auto& s : result.snapshots)
      for (std::size_t k = 0; k < s.z.size(); ++k) {
        o << s.t << ',' << s.z[k] << ',' << s.u[k] << ',' << s.gamma_dot[k] << ',' << s.tau[k] << ',' << s.p[k]
          << ',' << s.mu[k] << ',' << s.I[k] << ',' << s.Gamma[k] << ',' << s.A2_over_p[k] << ',' << s.f_tilde[k]
          << ',' << s.mu_s_ratio[k] << ',' << s.well_posedness[k];
        if (thermal) o << ',' << s.Theta[k];
        o << '\n';
      }
    put("profiles.csv", o);
  }
  {
    std::ostringstream o;
    o.precision(10);
    o << "t_s,slip_rate_m_per_s,slip_m,effective_friction,band_width_m,shaking,bulk_velocity_m_per_s,bulk_displacement_m\n";
    for (const auto& r : result.history)
      o << r.t << ',' << r.slip_rate << ',' << r.slip << ',' << r.effective_friction << ',' << r.band_width << ','
        << (r.shaking ? 1 : 0) << ',' << r.bulk_velocity << ',' << r.bulk_displacement << '\n';
    put("history.csv", o);
  }
  for (const auto& f : layer.write_vtu_series(dir)) files.push_back(f);
  return files;
}

}  // namespace vibrheo::fem
