#include "vibrheo/calibration/dataset.hpp"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <span>
#include <stdexcept>

#include "record_info.hpp"
#include "vibrheo/dem/hdf5_file.hpp"
#include "vibrheo/dem/run_record.hpp"

namespace vibrheo::calibration {

namespace fs = std::filesystem;
namespace h5 = dem::h5;

namespace {

constexpr const char* dataset_format = "vibrheo-dataset-1";

// Run name -> the labels of the design blocks, from DIR/sweep.json (empty if there is none).
std::map<std::string, std::string> labels_from_sweep(const fs::path& dir, const DatasetOptions& options) {
  std::map<std::string, std::string> labels;
  const fs::path file = dir / "sweep.json";
  std::error_code ec;
  if (!fs::exists(file, ec)) return labels;
  try {
    std::ifstream in(file);
    const auto j = nlohmann::json::parse(in);
    for (const auto& r : j.at("runs")) {
      std::string joined;
      for (const auto& l : r.at("labels")) {
        if (!joined.empty()) joined += ',';
        joined += l.get<std::string>();
      }
      labels[r.at("name").get<std::string>()] = joined;
    }
  } catch (const std::exception& e) {
    if (options.warn) options.warn(file.string() + ": unreadable (" + e.what() + "); the labels column stays empty");
  }
  return labels;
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
};
const IntColumn int_columns[] = {
    {"n_particles", &DatasetRow::n_particles},
    {"seed", &DatasetRow::seed},
    {"steps", &DatasetRow::steps},
    {"particles_total", &DatasetRow::particles_total},
};
const TextColumn text_columns[] = {
    {"name", &DatasetRow::name},
    {"record", &DatasetRow::record},
    {"labels", &DatasetRow::labels},
    {"code_version", &DatasetRow::code_version},
    {"vibration_input", &DatasetRow::vibration_input},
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
  {
    std::vector<std::int64_t> v(n);
    for (std::size_t k = 0; k < n; ++k) v[k] = d.rows[k].steady_state_reached ? 1 : 0;
    table.write("steady_state_reached", std::span<const std::int64_t>(v));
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
  file.close();
}

}  // namespace

DatasetReport build_dataset(const std::string& dir, const std::string& out, const DatasetOptions& options) {
  const fs::path base(dir);
  std::error_code ec;
  if (!fs::is_directory(base, ec)) throw std::runtime_error("dataset build: no such folder: " + dir);
  const fs::path runs = fs::is_directory(base / "runs", ec) ? base / "runs" : base;
  std::vector<fs::path> records;
  for (const auto& entry : fs::directory_iterator(runs, ec))
    if (entry.is_regular_file(ec) && entry.path().extension() == ".h5") records.push_back(entry.path());
  std::sort(records.begin(), records.end());
  const auto labels = labels_from_sweep(base, options);

  Dataset d;
  d.source = base.string();
  d.code_version = dem::code_version();
  DatasetReport report;
  for (const auto& path : records) {
    try {
      DatasetRow row = read_run_row(path.string(), options.series_points);
      if (const auto it = labels.find(row.name); it != labels.end()) row.labels = it->second;
      d.rows.push_back(std::move(row));
    } catch (const std::exception& e) {
      ++report.refused;
      if (options.warn) options.warn("refused " + path.string() + ": " + e.what());
    }
  }
  report.rows = d.rows.size();
  if (d.rows.empty())
    throw std::runtime_error("dataset build: no readable run record in " + runs.string() + " (" +
                             std::to_string(records.size()) + " .h5 files, " + std::to_string(report.refused) +
                             " refused); nothing written");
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

Dataset read_dataset(const std::string& path) {
  const auto file = h5::File::open_read(path);
  const auto root = file.root();
  if (!root.has_attribute("format") || root.attribute_string("format") != dataset_format)
    throw std::runtime_error(path + ": not a vibrheo dataset (no format = \"" + std::string(dataset_format) +
                             "\" attribute)");
  Dataset d;
  d.source = root.attribute_string("source");
  d.code_version = root.attribute_string("code_version");
  const auto n = static_cast<std::size_t>(root.attribute_int("n_rows"));
  const auto table = root.open_group("table");
  d.rows.resize(n);
  auto check = [&](const char* name, std::size_t size) {
    if (size != n)
      throw std::runtime_error(path + ": /table/" + name + ": " + std::to_string(size) + " rows, expected " +
                               std::to_string(n));
  };
  for (const auto& col : double_columns) {
    const auto v = table.read_doubles(col.name);
    check(col.name, v.size());
    for (std::size_t k = 0; k < n; ++k) d.rows[k].*col.member = v[k];
  }
  for (const auto& col : int_columns) {
    const auto v = table.read_ints(col.name);
    check(col.name, v.size());
    for (std::size_t k = 0; k < n; ++k) d.rows[k].*col.member = v[k];
  }
  {
    const auto v = table.read_ints("steady_state_reached");
    check("steady_state_reached", v.size());
    for (std::size_t k = 0; k < n; ++k) d.rows[k].steady_state_reached = v[k] != 0;
  }
  for (const auto& col : text_columns) {
    const auto v = table.read_strings(col.name);
    check(col.name, v.size());
    for (std::size_t k = 0; k < n; ++k) d.rows[k].*col.member = v[k];
  }
  if (root.has("series")) {
    const auto series = root.open_group("series");
    for (auto& row : d.rows) {
      if (!series.has(row.name)) continue;
      const auto g = series.open_group(row.name);
      row.series_strain = g.read_doubles("strain");
      row.series_mu = g.read_doubles("mu");
    }
  }
  return d;
}

}  // namespace vibrheo::calibration
