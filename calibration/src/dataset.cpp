#include "vibrheo/calibration/dataset.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <span>
#include <stdexcept>

#include "record_info.hpp"
#include "vibrheo/calibration/known_runs.hpp"
#include "vibrheo/calibration/sweep_design.hpp"
#include "vibrheo/dem/hdf5_file.hpp"
#include "vibrheo/dem/run_record.hpp"
#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/fnv1a.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::calibration {

namespace fs = std::filesystem;
namespace h5 = dem::h5;

namespace {

constexpr const char* dataset_format = "vibrheo-dataset-2";
constexpr const char* dataset_format_v1 = "vibrheo-dataset-1";

// What DIR/sweep.json says of each run: the labels of the design blocks that asked for it, and the known
// dataset it was taken from ("" for none). Empty if there is no sweep.json.
struct SweepRunInfo {
  std::string labels, known_from;
};
std::map<std::string, SweepRunInfo> runs_from_sweep(const fs::path& dir, const DatasetOptions& options) {
  std::map<std::string, SweepRunInfo> runs;
  const fs::path file = dir / "sweep.json";
  std::error_code ec;
  if (!fs::exists(file, ec)) return runs;
  try {
    std::ifstream in(file);
    const auto j = nlohmann::json::parse(in);
    for (const auto& r : j.at("runs")) {
      SweepRunInfo info;
      for (const auto& l : r.at("labels")) {
        if (!info.labels.empty()) info.labels += ',';
        info.labels += l.get<std::string>();
      }
      info.known_from = r.value("known_from", std::string());
      runs[r.at("name").get<std::string>()] = info;
    }
  } catch (const std::exception& e) {
    if (options.warn) options.warn(file.string() + ": unreadable (" + e.what() + "); the labels column stays empty");
  }
  return runs;
}

}  // namespace

DatasetRow read_run_row(const std::string& record, std::size_t series_points) {
  const fs::path path(record);
  const auto info = detail::read_record_info(path.string());
  const auto& r = info.record;
  const auto& c = r.config;
  DatasetRow row;
  row.record = path.filename().string();
  row.name = path.stem().string();
  row.code_version = r.code_version;
  row.engine = r.engine;
  row.origin = "record " + path.string();
  row.results_version = r.results_version;
  row.vibration_input = c.A_tilde <= 0.0 ? "none" : c.Gamma ? "Gamma" : c.f_tilde ? "f_tilde" : "none";
  row.I_target = c.I;
  row.p_tilde = c.p_tilde;
  row.e_n = c.e_n;
  row.A_tilde = c.A_tilde;
  row.Gamma = r.Gamma;
  row.f_tilde = r.f_tilde;
  row.A2_over_p = r.A2_over_p;
  row.mu_g = c.mu_g;
  row.L = c.L;
  row.strain = c.strain;
  row.steps_per_collision = info.steps_per_collision;
  row.n_particles = static_cast<std::int64_t>(c.n_particles);
  row.seed = static_cast<std::int64_t>(c.seed);
  row.mu = r.summary.mu;
  row.mu_stderr = r.summary.mu_stderr;
  row.I = r.summary.I;
  row.H_mean = r.summary.H_mean;
  row.coordination = r.summary.coordination_mean;
  row.F_normal_over_F_p = r.summary.F_normal_mean / (c.L * c.L);  // F_p = p L^2 = L^2
  row.steady_start_strain = r.summary.steady_start_strain;
  row.steady_state_reached = r.summary.steady_state_reached;
  row.steps = r.steps;
  row.particles_total = info.particles_total;
  row.particle_steps = info.particle_steps();
  row.wall_s = r.wall_s;
  row.preparation_wall_s = info.preparation_wall_s;
  if (series_points > 0) detail::read_decimated_series(path.string(), series_points, row.series_strain, row.series_mu);
  if (r.profile) {
    const auto& prof = *r.profile;
    row.has_profile = true;
    row.T_bulk = prof.T_bulk;
    row.T_inst_bulk = prof.T_inst_bulk;
    row.profile_z = prof.z;
    row.profile_grains = prof.grains;
    row.profile_vx = prof.vx;
    row.profile_T = prof.T;
    row.profile_T_inst = prof.T_inst;
    row.profile_phi = prof.phi;
  }
  return row;
}

namespace {

// The columns, each once: name, unit, and how to get and set it (one list for the writer and the reader).
struct DoubleColumn {
  const char* name;
  const char* unit;
  double DatasetRow::*member;
};
struct IntColumn {
  const char* name;
  std::int64_t DatasetRow::*member;
};
struct TextColumn {
  const char* name;
  std::string DatasetRow::*member;
};

const DoubleColumn double_columns[] = {
    {"I_target", "", &DatasetRow::I_target},
    {"p_tilde", "", &DatasetRow::p_tilde},
    {"e_n", "", &DatasetRow::e_n},
    {"A_tilde", "d", &DatasetRow::A_tilde},
    {"Gamma", "", &DatasetRow::Gamma},
    {"f_tilde", "", &DatasetRow::f_tilde},
    {"A2_over_p", "", &DatasetRow::A2_over_p},
    {"mu_g", "", &DatasetRow::mu_g},
    {"L", "d", &DatasetRow::L},
    {"strain", "", &DatasetRow::strain},
    {"steps_per_collision", "", &DatasetRow::steps_per_collision},
    {"mu", "", &DatasetRow::mu},
    {"mu_stderr", "", &DatasetRow::mu_stderr},
    {"I", "", &DatasetRow::I},
    {"H_mean", "d", &DatasetRow::H_mean},
    {"coordination", "", &DatasetRow::coordination},
    {"F_normal_over_F_p", "", &DatasetRow::F_normal_over_F_p},
    {"steady_start_strain", "", &DatasetRow::steady_start_strain},
    {"particle_steps", "", &DatasetRow::particle_steps},
    {"wall_s", "s", &DatasetRow::wall_s},
    {"preparation_wall_s", "s", &DatasetRow::preparation_wall_s},
    {"T_bulk", "p/rho", &DatasetRow::T_bulk},
    {"T_inst_bulk", "p/rho", &DatasetRow::T_inst_bulk},
};
// Columns format 1 lacks (their defaults stand when reading one).
bool added_in_format_2(const char* column) {
  const std::string c(column);
  return c == "T_bulk" || c == "T_inst_bulk" || c == "results_version" || c == "origin" || c == "has_profile";
}
const IntColumn int_columns[] = {
    {"n_particles", &DatasetRow::n_particles},
    {"seed", &DatasetRow::seed},
    {"steps", &DatasetRow::steps},
    {"particles_total", &DatasetRow::particles_total},
    {"results_version", &DatasetRow::results_version},
};
const TextColumn text_columns[] = {
    {"name", &DatasetRow::name},
    {"record", &DatasetRow::record},
    {"labels", &DatasetRow::labels},
    {"code_version", &DatasetRow::code_version},
    {"vibration_input", &DatasetRow::vibration_input},
    {"origin", &DatasetRow::origin},
    {"engine", &DatasetRow::engine},
};

// The profile arrays of a row, each once: name and member.
struct ProfileArray {
  const char* name;
  std::vector<double> DatasetRow::*member;
};
const ProfileArray profile_arrays[] = {
    {"z", &DatasetRow::profile_z},       {"grains", &DatasetRow::profile_grains}, {"vx", &DatasetRow::profile_vx},
    {"T", &DatasetRow::profile_T},       {"T_inst", &DatasetRow::profile_T_inst}, {"phi", &DatasetRow::profile_phi},
};

const std::pair<const char*, bool DatasetRow::*> flag_columns[] = {
    {"steady_state_reached", &DatasetRow::steady_state_reached},
    {"has_profile", &DatasetRow::has_profile},
};

void write_file(const std::string& path, const Dataset& d, bool with_series) {
  auto file = h5::File::create(path);
  auto root = file.root();
  root.set_attribute("format", std::string(dataset_format));
  root.set_attribute("creator", std::string("vibrheo dataset build"));
  root.set_attribute("code_version", d.code_version);
  root.set_attribute("source", d.source);
  root.set_attribute("n_rows", static_cast<std::int64_t>(d.rows.size()));
  root.set_attribute("units", std::string("d = rho = p = 1 (mean diameter, grain density, confining pressure)"));
  auto table = root.create_group("table");
  const std::size_t n = d.rows.size();
  for (const auto& col : double_columns) {
    std::vector<double> v(n);
    for (std::size_t k = 0; k < n; ++k) v[k] = d.rows[k].*col.member;
    table.write(col.name, std::span<const double>(v));
    if (*col.unit) table.dataset(col.name).set_attribute("unit", std::string(col.unit));
  }
  for (const auto& col : int_columns) {
    std::vector<std::int64_t> v(n);
    for (std::size_t k = 0; k < n; ++k) v[k] = d.rows[k].*col.member;
    table.write(col.name, std::span<const std::int64_t>(v));
  }
  for (const auto& [name, member] : flag_columns) {
    std::vector<std::int64_t> v(n);
    for (std::size_t k = 0; k < n; ++k) v[k] = d.rows[k].*member ? 1 : 0;
    table.write(name, std::span<const std::int64_t>(v));
  }
  for (const auto& col : text_columns) {
    std::vector<std::string> v(n);
    for (std::size_t k = 0; k < n; ++k) v[k] = d.rows[k].*col.member;
    table.write_strings(col.name, v);
  }
  if (with_series) {
    auto series = root.create_group("series");
    series.set_attribute("description", std::string("F_tau/F_p against strain, block means of consecutive samples"));
    for (const auto& row : d.rows) {
      auto g = series.create_group(row.name);
      g.write("strain", std::span<const double>(row.series_strain));
      g.write("mu", std::span<const double>(row.series_mu));
    }
  }
  if (std::any_of(d.rows.begin(), d.rows.end(), [](const DatasetRow& r) { return r.has_profile; })) {
    auto profiles = root.create_group("profiles");
    profiles.set_attribute("description", std::string("steady height profiles (dem/height_profiles.hpp): z above the "
                                                      "bottom wall's inner surface, grains per bin, vx, T, T_inst, phi"));
    for (const auto& row : d.rows) {
      if (!row.has_profile) continue;
      auto g = profiles.create_group(row.name);
      for (const auto& a : profile_arrays) g.write(a.name, std::span<const double>(row.*a.member));
    }
  }
  file.close();
}

}  // namespace

namespace {

// The runs sweep.json took from known datasets and that have no record here: their rows, copied from those
// datasets (read once each), labelled as the sweep labels them, their origin naming the dataset. Then the
// rows in name order.
std::size_t merge_known_rows(const std::map<std::string, SweepRunInfo>& sweep_runs, const DatasetOptions& options,
                             Dataset& d) {
  std::size_t merged = 0;
  std::set<std::string> have;
  for (const auto& r : d.rows) have.insert(r.name);
  std::map<std::string, std::map<std::string, const DatasetRow*>> index;  // dataset -> name -> row
  std::map<std::string, Dataset> loaded;
  for (const auto& [name, info] : sweep_runs) {
    if (info.known_from.empty() || have.count(name)) continue;
    if (!loaded.count(info.known_from)) {
      try {
        auto& k = loaded[info.known_from] = read_dataset(info.known_from);
        for (const auto& r : k.rows) index[info.known_from][r.name] = &r;
      } catch (const std::exception& e) {
        throw std::runtime_error("dataset build: the known dataset " + info.known_from +
                                 " that sweep.json names is unreadable (" + e.what() + "); nothing written");
      }
    }
    const auto& rows = index[info.known_from];
    const auto it = rows.find(name);
    if (it == rows.end())
      throw std::runtime_error("dataset build: sweep.json takes run " + name + " from " + info.known_from +
                               ", which has no such row; nothing written");
    DatasetRow row = *it->second;
    row.labels = info.labels;
    if (row.origin.rfind("known ", 0) != 0)
      row.origin = "known " + info.known_from + (row.origin.empty() ? "" : " (" + row.origin + ")");
    if (options.series_points == 0) {
      row.series_strain.clear();
      row.series_mu.clear();
    }
    d.rows.push_back(std::move(row));
    ++merged;
  }
  std::sort(d.rows.begin(), d.rows.end(), [](const DatasetRow& a, const DatasetRow& b) { return a.name < b.name; });
  return merged;
}

// What a design says of each run: its labels and the known dataset that holds it.
std::map<std::string, SweepRunInfo> runs_from_design(const SweepDesign& design) {
  const KnownRuns known(design.settings.known);
  std::map<std::string, SweepRunInfo> runs;
  for (const auto& r : design.runs) {
    SweepRunInfo info;
    for (const auto& l : r.labels) info.labels += (info.labels.empty() ? "" : ",") + l;
    info.known_from = known.find(r).dataset;
    runs[r.name] = info;
  }
  return runs;
}

}  // namespace

DatasetReport build_dataset(const std::string& dir, const std::string& out, const DatasetOptions& options) {
  const fs::path base(dir);
  std::error_code ec;
  if (!fs::is_directory(base, ec))
    throw rheology::InputError("dir", "'" + dir + "' " + (fs::exists(base, ec) ? "is not a folder" : "does not exist") +
                                          "; allowed: a sweep folder (or a folder of run records)");
  const fs::path runs = fs::is_directory(base / "runs", ec) ? base / "runs" : base;
  // The dataset must not land among the records it is built from (it would replace one, or be read as one).
  const fs::path out_dir = fs::weakly_canonical(fs::absolute(fs::path(out)).parent_path(), ec);
  if (!ec && out_dir == fs::weakly_canonical(fs::absolute(runs), ec))
    throw rheology::InputError("out", "'" + out + "' is in the folder of the run records it is built from (" +
                                          runs.string() + "); allowed: a path outside it");
  std::vector<fs::path> records;
  for (const auto& entry : fs::directory_iterator(runs, ec))
    if (entry.is_regular_file(ec) && entry.path().extension() == ".h5") records.push_back(entry.path());
  std::sort(records.begin(), records.end());
  const auto sweep_runs = options.design ? runs_from_design(*options.design) : runs_from_sweep(base, options);

  Dataset d;
  d.source = base.string();
  d.code_version = dem::code_version();
  DatasetReport report;
  for (const auto& path : records) {
    try {
      DatasetRow row = read_run_row(path.string(), options.series_points);
      if (const auto it = sweep_runs.find(row.name); it != sweep_runs.end()) row.labels = it->second.labels;
      d.rows.push_back(std::move(row));
    } catch (const std::exception& e) {
      ++report.refused;
      if (options.warn) options.warn("refused " + path.string() + ": " + e.what());
    }
  }
  report.known = merge_known_rows(sweep_runs, options, d);
  report.rows = d.rows.size();
  for (const auto& row : d.rows) ++report.engines[row.engine];
  if (d.rows.empty())
    throw std::runtime_error("dataset build: no readable run record in " + runs.string() + " (" +
                             std::to_string(records.size()) + " .h5 files, " + std::to_string(report.refused) +
                             " refused); nothing written");
  rheology::remove_stale_temporaries(out);
  const std::string tmp = out + ".tmp." + std::to_string(::getpid());
  try {
    write_file(tmp, d, options.series_points > 0);
    fs::rename(tmp, out);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  report.output = out;
  return report;
}

void write_dataset(const std::string& path, const Dataset& dataset) {
  const bool with_series = std::any_of(dataset.rows.begin(), dataset.rows.end(),
                                       [](const DatasetRow& r) { return !r.series_strain.empty(); });
  rheology::remove_stale_temporaries(path);
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  std::error_code ec;
  try {
    write_file(tmp, dataset, with_series);
    fs::rename(tmp, path);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
}

Dataset read_dataset(const std::string& path, h5::LegacyFormat legacy) {
  const auto file = h5::File::open_read(path, legacy);
  const auto root = file.root();
  const std::string format = root.has_attribute("format") ? root.attribute_string("format") : "";
  if (format != dataset_format && format != dataset_format_v1)
    throw std::runtime_error(path + ": not a vibrheo dataset (no format = \"" + std::string(dataset_format) +
                             "\" or \"" + dataset_format_v1 + "\" attribute)");
  const bool v1 = format == dataset_format_v1;
  // Format 1 stored its source folder as a variable-length string; format 2 has fixed-length strings only,
  // and a variable-length one there is refused before HDF5 reads its global heap (h5::VariableLength).
  const auto vlen = v1 ? h5::VariableLength::accepted : h5::VariableLength::refused;
  Dataset d;
  d.source = root.attribute_string("source", vlen);
  d.code_version = root.attribute_string("code_version");
  const auto n_rows = root.attribute_int("n_rows");
  const auto table = root.open_group("table");
  // n_rows must be what the name column holds, checked before anything is sized by it.
  const auto name_shape = table.shape("name");
  if (n_rows < 0 || name_shape.size() != 1 || name_shape[0] != static_cast<std::size_t>(n_rows))
    throw std::runtime_error(path + ": n_rows = " + std::to_string(n_rows) + " does not match /table/name (corrupt)");
  const auto n = static_cast<std::size_t>(n_rows);
  d.rows.resize(n);
  auto check = [&](const char* name, std::size_t size) {
    if (size != n)
      throw std::runtime_error(path + ": /table/" + name + ": " + std::to_string(size) + " rows, expected " +
                               std::to_string(n));
  };
  for (const auto& col : double_columns) {
    if (v1 && added_in_format_2(col.name)) continue;
    const auto v = table.read_doubles(col.name);
    check(col.name, v.size());
    for (std::size_t k = 0; k < n; ++k) d.rows[k].*col.member = v[k];
  }
  for (const auto& col : int_columns) {
    if (v1 && added_in_format_2(col.name)) continue;
    const auto v = table.read_ints(col.name);
    check(col.name, v.size());
    for (std::size_t k = 0; k < n; ++k) d.rows[k].*col.member = v[k];
  }
  for (const auto& [name, member] : flag_columns) {
    if (v1 && added_in_format_2(name)) continue;
    const auto v = table.read_ints(name);
    check(name, v.size());
    for (std::size_t k = 0; k < n; ++k) d.rows[k].*member = v[k] != 0;
  }
  for (const auto& col : text_columns) {
    if (v1 && added_in_format_2(col.name)) continue;
    // Datasets built before records named their engine have no engine column: their runs are vibrheo's.
    if (std::string(col.name) == "engine" && !table.has(col.name)) continue;
    const auto v = table.read_strings(col.name, vlen);
    check(col.name, v.size());
    for (std::size_t k = 0; k < n; ++k) d.rows[k].*col.member = v[k];
  }
  if (v1)  // format 1 has no origin column: its rows came from its source folder's records
    for (auto& row : d.rows) row.origin = "record " + (fs::path(d.source) / "runs" / row.record).string();
  if (root.has("series")) {
    const auto series = root.open_group("series");
    for (auto& row : d.rows) {
      if (!series.has(row.name)) continue;
      const auto g = series.open_group(row.name);
      row.series_strain = g.read_doubles("strain");
      row.series_mu = g.read_doubles("mu");
    }
  }
  if (root.has("profiles")) {
    const auto profiles = root.open_group("profiles");
    for (auto& row : d.rows) {
      if (!row.has_profile) continue;
      if (!profiles.has(row.name))
        throw std::runtime_error(path + ": /profiles/" + row.name + ": missing (the row says it has a profile)");
      const auto g = profiles.open_group(row.name);
      for (const auto& a : profile_arrays) row.*a.member = g.read_doubles(a.name);
    }
  } else {
    for (const auto& row : d.rows)
      if (row.has_profile)
        throw std::runtime_error(path + ": /profiles: missing (row " + row.name + " says it has a profile)");
  }
  return d;
}

Dataset read_dataset_input(const std::string& field, const std::string& path, h5::LegacyFormat legacy) {
  try {
    return read_dataset(path, legacy);
  } catch (const std::exception& e) {
    throw rheology::InputError(field, "cannot read '" + path + "' as a vibrheo dataset: " + e.what());
  }
}

void check_rows(const Dataset& d) {
  struct Rule {
    const char* column;
    double DatasetRow::*member;
    double lo;
    bool lo_open;
    double hi;
    const char* allowed;
  };
  const double inf = std::numeric_limits<double>::infinity();
  const Rule rules[] = {
      {"mu", &DatasetRow::mu, -inf, true, inf, "a finite number"},
      {"mu_stderr", &DatasetRow::mu_stderr, 0.0, false, inf, "a finite number >= 0"},
      {"p_tilde", &DatasetRow::p_tilde, 0.0, true, inf, "a finite number > 0"},
      {"e_n", &DatasetRow::e_n, 0.0, true, 1.0, "(0, 1]"},
      {"I_target", &DatasetRow::I_target, 0.0, true, inf, "a finite number > 0"},
      {"I", &DatasetRow::I, 0.0, false, inf, "a finite number >= 0"},
      {"A_tilde", &DatasetRow::A_tilde, 0.0, false, inf, "a finite number >= 0"},
      {"Gamma", &DatasetRow::Gamma, 0.0, false, inf, "a finite number >= 0"},
      {"f_tilde", &DatasetRow::f_tilde, 0.0, false, inf, "a finite number >= 0"},
      {"A2_over_p", &DatasetRow::A2_over_p, 0.0, false, inf, "a finite number >= 0"},
  };
  for (std::size_t k = 0; k < d.rows.size(); ++k) {
    const auto& row = d.rows[k];
    for (const auto& r : rules) {
      const double v = row.*r.member;
      const bool ok = std::isfinite(v) && (r.lo_open ? v > r.lo : v >= r.lo) && v <= r.hi;
      if (!ok)
        throw rheology::InputError("dataset", "row " + std::to_string(k) + " (" + row.name + "): " + r.column + " = " +
                                                  rheology::format_number(v) + "; allowed: " + r.allowed);
    }
  }
}

std::string dataset_hash(const Dataset& d) {
  rheology::Fnv1a h;
  auto bytes = [&h](const void* data, std::size_t size) { h.add(data, size); };
  auto text = [&](const std::string& s) {
    const std::uint64_t n = s.size();
    bytes(&n, sizeof n);
    bytes(s.data(), s.size());
  };
  auto doubles = [&](const std::vector<double>& v) {
    const std::uint64_t n = v.size();
    bytes(&n, sizeof n);
    if (!v.empty()) bytes(v.data(), v.size() * sizeof(double));
  };
  for (const auto& row : d.rows) {
    for (const auto& col : double_columns) bytes(&(row.*col.member), sizeof(double));
    for (const auto& col : int_columns) bytes(&(row.*col.member), sizeof(std::int64_t));
    for (const auto& [name, member] : flag_columns) {
      const std::uint8_t flag = row.*member ? 1 : 0;
      bytes(&flag, 1);
    }
    for (const auto& col : text_columns)
      if (std::string(col.name) != "origin" && std::string(col.name) != "labels" && std::string(col.name) != "engine")
        text(row.*col.member);
    doubles(row.series_strain);
    doubles(row.series_mu);
    for (const auto& a : profile_arrays) doubles(row.*a.member);
  }
  return "rows-fnv1a64:" + h.hex();
}

}  // namespace vibrheo::calibration
