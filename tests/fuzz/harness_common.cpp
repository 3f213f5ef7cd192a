// What the fuzz harnesses share: the one place that says which exceptions are expected input errors
// (run_harness), the scratch folder the file-based harnesses write their input to, and the small run record and
// dataset written with the project's own writers that seed the HDF5 harnesses.
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "fuzz_harness.hpp"
#include "vibrheo/calibration/dataset.hpp"
#include "vibrheo/dem/hdf5_file.hpp"
#include "vibrheo/dem/run_record.hpp"
#include "vibrheo/dem/shear_cell.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/law_file.hpp"

namespace vibrheo::fuzz {

bool run_harness(const Harness& harness, Bytes input) {
  // The documented input errors: rheology::InputError is a std::invalid_argument; dem::h5::Error, toml's
  // parse_error, std::filesystem::filesystem_error are std::runtime_errors. Finding is a std::logic_error,
  // like std::out_of_range and std::length_error, and leaves, as does everything else.
  try {
    harness.run(input);
    return true;
  } catch (const std::invalid_argument&) {
  } catch (const std::runtime_error&) {
  }
  return false;
}

Settings& settings() {
  static Settings s;
  return s;
}

namespace {

struct ScratchDir {
  std::string path;
  ~ScratchDir() {
    std::error_code ec;
    if (!path.empty() && owned) std::filesystem::remove_all(path, ec);
  }
  bool owned = false;
};

ScratchDir& scratch() {
  static ScratchDir dir;
  return dir;
}

}  // namespace

const std::string& scratch_dir() {
  auto& dir = scratch();
  if (dir.path.empty()) {
    if (!settings().scratch_dir.empty()) {
      dir.path = settings().scratch_dir;
    } else {
      // /dev/shm when there is one: the HDF5 harnesses write a file per input.
      std::error_code ec;
      const std::filesystem::path base =
          std::filesystem::is_directory("/dev/shm", ec) ? std::filesystem::path("/dev/shm")
                                                        : std::filesystem::temp_directory_path();
      dir.path = (base / ("vibrheo-fuzz-" + std::to_string(::getpid()))).string();
      dir.owned = true;
    }
    std::filesystem::create_directories(dir.path);
  }
  return dir.path;
}

std::string write_scratch_file(const std::string& name, Bytes input) {
  const std::string path = (std::filesystem::path(scratch_dir()) / name).string();
  // A new file each time, not the old one truncated: HDF5 recognises a file it still holds open by its inode
  // (after a corrupt file HDF5 1.10 may hold one internally) and would reuse what it read of the old content.
  std::error_code ec;
  std::filesystem::remove(path, ec);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(input.data()), static_cast<std::streamsize>(input.size()));
  out.close();
  if (!out) throw std::logic_error("fuzz harness: cannot write the scratch file " + path);
  return path;
}

void write_small_run_record(const std::string& path) {
  dem::ShearCellConfig c;
  c.n_particles = 10;
  c.L = 4.0;
  c.I = 1e-2;
  c.p_tilde = 1e-3;
  c.e_n = 0.5;
  c.strain = 0.05;
  c.steps_per_collision = 20.0;
  c.samples_per_strain = 400.0;
  c.seed = 7;
  dem::ShearCell cell(c);
  cell.run();
  dem::write_run_record(path, cell, cell.summarise());
}

void write_small_dataset(const std::string& path) {
  calibration::Dataset d;
  d.source = "fuzz/generated";
  d.code_version = "fuzz";
  for (int k = 0; k < 3; ++k) {
    calibration::DatasetRow r;
    r.name = "run" + std::to_string(k);
    r.record = r.name + ".h5";
    r.labels = k == 0 ? "grid-1" : "grid-1,list-1";
    r.code_version = "0.1.0";
    r.vibration_input = k == 0 ? "none" : k == 1 ? "Gamma" : "f_tilde";
    r.origin = "record fuzz/runs/" + r.record;
    r.I_target = 1e-3;
    r.p_tilde = 1e-3;
    r.e_n = 0.5;
    r.A_tilde = k == 0 ? 0.0 : 0.1;
    r.Gamma = k == 0 ? 0.0 : 3.0;
    r.f_tilde = k == 0 ? 0.0 : 0.17;
    r.A2_over_p = k == 0 ? 0.0 : 10.0;
    r.L = 10.0;
    r.strain = 2.0;
    r.steps_per_collision = 100.0;
    r.n_particles = 2000;
    r.seed = k + 1;
    r.mu = 0.1 - 0.02 * k;
    r.mu_stderr = 0.005;
    r.I = 1e-3;
    r.H_mean = 20.0;
    r.coordination = 4.5;
    r.F_normal_over_F_p = 1.0;
    r.steady_start_strain = 0.5;
    r.steady_state_reached = true;
    r.steps = 100000;
    r.particles_total = 2400;
    r.particle_steps = 2.4e8;
    r.wall_s = 10.0;
    r.preparation_wall_s = 1.0;
    if (k == 1) {
      r.series_strain = {0.0, 0.5, 1.0, 1.5, 2.0};
      r.series_mu = {0.0, 0.09, 0.08, 0.081, 0.079};
    }
    if (k == 2) {
      r.has_profile = true;
      r.T_bulk = 1e-4;
      r.T_inst_bulk = 2e-4;
      r.profile_z = {0.5, 1.5, 2.5};
      r.profile_grains = {10.0, 12.0, 11.0};
      r.profile_vx = {0.0, 0.01, 0.02};
      r.profile_T = {1e-4, 1e-4, 1e-4};
      r.profile_T_inst = {2e-4, 2e-4, 2e-4};
      r.profile_phi = {0.6, 0.6, 0.6};
    }
    d.rows.push_back(r);
  }
  calibration::write_dataset(path, d);
}

std::vector<std::filesystem::path> write_generated_seeds(const std::string& harness,
                                                         const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> out;
  const std::filesystem::path d = dir / harness;
  auto file = [&](const std::string& name) {
    std::filesystem::create_directories(d);
    out.push_back(d / name);
    return out.back().string();
  };
  if (harness == "law_file") {
    auto P = rheology::VibrationLawParameters::paper_figures();
    std::ofstream(file("paper-figures.json")) << rheology::to_law_json(P);
    P.rate.form = "jfp";
    P.rate.mu_2 = 0.238;
    P.rate.I_0 = 0.043;
    P.label = "paper figures, JFP rate part";
    std::ofstream(file("paper-figures-jfp.json")) << rheology::to_law_json(P);
  } else if (harness == "run_record_bytes" || harness == "run_record_edits") {
    write_small_run_record(file("small-run-record.h5"));
  } else if (harness == "dataset_bytes" || harness == "dataset_edits") {
    write_small_dataset(file("small-dataset-format-2.h5"));
  }
  return out;
}

}  // namespace vibrheo::fuzz
