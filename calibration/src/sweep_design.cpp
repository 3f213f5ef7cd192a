#include "vibrheo/calibration/sweep_design.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/fnv1a.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/toml_table.hpp"

namespace vibrheo::calibration {

using rheology::InputError;

namespace {

std::string short_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

// A number node's value; an integer that no double holds exactly is refused by field (toml++ declines it).
double number_of(const toml::node& n, const std::string& field, const std::string& where) {
  if (const auto v = n.value<double>()) return *v;
  throw rheology::inexact_integer_error(field, where, *n.value<std::int64_t>());
}

using rheology::TomlTable;
std::string line_of(const std::string& origin, const toml::node& n) { return rheology::toml_line(origin, n); }

// A number written with at most 12 significant digits, so that generated grids give 0.1, not
// 0.10000000000000002 (the names and the report stay readable; the values stay exact to 1e-12).
double round12(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.12g", v);
  return std::strtod(b, nullptr);
}

// ---------------------------------------------------------------------------------------------
// The fixed shear-cell settings: every ShearCellConfig field under its C++ name.

const std::set<std::string> cell_keys{
    "I",         "p_tilde",        "e_n",          "A_tilde",    "Gamma",
    "f_tilde",   "mu_g",           "n_particles",  "L",          "strain",
    "seed",      "contact",        "damping",      "steps_per_collision", "skin",
    "polydispersity", "diameter_cut", "wall_spacing", "top_wall_mass", "samples_per_strain",
    "max_overlap", "initial_solid_fraction", "preparation_drag", "preparation_max_time"};

// Where a fixed setting was given: its full name (cell.strain, grid[0].cell.strain) and line.
struct KeyOrigin {
  std::string field, where;
};

// Reads the keys of [cell] (or a block's cell = {...}) over `c`; remembers where each key was.
void read_cell(const TomlTable& t, dem::ShearCellConfig& c, std::map<std::string, KeyOrigin>& where) {
  t.allow(cell_keys);
  auto num = [&](const char* key, double& out) {
    if (const auto v = t.number(key)) {
      out = *v;
      where[key] = {t.field(key), t.where(key)};
    }
  };
  auto opt = [&](const char* key, std::optional<double>& out) {
    if (const auto v = t.number(key)) {
      out = *v;
      where[key] = {t.field(key), t.where(key)};
    }
  };
  num("I", c.I);
  num("p_tilde", c.p_tilde);
  num("e_n", c.e_n);
  num("A_tilde", c.A_tilde);
  opt("Gamma", c.Gamma);
  opt("f_tilde", c.f_tilde);
  if (t.has("Gamma") && t.has("f_tilde"))
    throw InputError(t.field("f_tilde"), t.where("f_tilde") + ": given with Gamma; allowed: Gamma or f_tilde");
  if (t.has("Gamma")) c.f_tilde.reset();
  if (t.has("f_tilde")) c.Gamma.reset();
  num("mu_g", c.mu_g);
  if (const auto v = t.integer("n_particles", 10, 100000000)) {
    c.n_particles = static_cast<std::size_t>(*v);
    where["n_particles"] = {t.field("n_particles"), t.where("n_particles")};
  }
  num("L", c.L);
  num("strain", c.strain);
  if (const auto v = t.integer("seed", 0, std::int64_t{1} << 53)) {
    c.seed = static_cast<std::uint64_t>(*v);
    where["seed"] = {t.field("seed"), t.where("seed")};
  }
  if (const auto v = t.text("contact")) {
    c.contact = *v;
    where["contact"] = {t.field("contact"), t.where("contact")};
  }
  if (const auto v = t.text("damping")) {
    c.damping = *v;
    where["damping"] = {t.field("damping"), t.where("damping")};
  }
  num("steps_per_collision", c.steps_per_collision);
  num("skin", c.skin);
  num("polydispersity", c.polydispersity);
  num("diameter_cut", c.diameter_cut);
  num("wall_spacing", c.wall_spacing);
  opt("top_wall_mass", c.top_wall_mass);
  num("samples_per_strain", c.samples_per_strain);
  num("max_overlap", c.max_overlap);
  num("initial_solid_fraction", c.initial_solid_fraction);
  num("preparation_drag", c.preparation_drag);
  num("preparation_max_time", c.preparation_max_time);
}

// ShearCellConfig::validate names fields as the command line does ("p-tilde", "en"); the sweep file
// spells them as the struct does.
std::string key_of_cli_field(std::string field) {
  if (field == "en") return "e_n";
  for (char& ch : field)
    if (ch == '-') ch = '_';
  return field;
}

// ---------------------------------------------------------------------------------------------
// Design blocks.

const std::set<std::string> axis_keys{"I", "p_tilde", "e_n", "A_tilde", "A2_over_p", "Gamma", "f_tilde", "seed"};

struct Axis {
  std::vector<double> values;
  std::string where;
};

// A number, a non-empty list of numbers, or a range {from, to, n, spacing}.
Axis read_axis(const TomlTable& t, const char* key) {
  const toml::node* n = t.get(key);
  Axis axis;
  axis.where = t.where(key);
  const std::string field = t.field(key);
  if (n->is_number()) {
    axis.values.push_back(number_of(*n, field, axis.where));
  } else if (const toml::array* a = n->as_array()) {
    if (a->empty()) throw InputError(field, axis.where + ": empty list; allowed: one or more numbers");
    for (const auto& e : *a) {
      if (!e.is_number())
        throw InputError(field, line_of(t.origin(), e) + ": expected a number in the list");
      axis.values.push_back(number_of(e, field, line_of(t.origin(), e)));
    }
  } else if (const toml::table* r = n->as_table()) {
    const TomlTable range(r, field, t.origin());
    range.allow({"from", "to", "n", "spacing"});
    for (const char* k : {"from", "to", "n", "spacing"})
      if (!range.has(k))
        throw InputError(range.field(k), range.where() + ": missing; a range is {from, to, n, spacing = \"log\" "
                                                         "or \"linear\"}");
    const double from = *range.number("from"), to = *range.number("to");
    const auto count = *range.integer("n", 1, 100000);
    const std::string spacing = *range.text("spacing");
    if (spacing != "log" && spacing != "linear")
      throw InputError(range.field("spacing"), range.where("spacing") + ": got \"" + spacing +
                                                   "\"; allowed: \"log\", \"linear\"");
    if (spacing == "log" && !(from > 0.0 && to > 0.0))
      throw InputError(range.field("from"), range.where("from") + ": a log range needs from > 0 and to > 0");
    if (count == 1 && from != to)
      throw InputError(range.field("n"), range.where("n") + ": n = 1 needs from = to; allowed: n >= 2");
    for (std::int64_t k = 0; k < count; ++k) {
      const double s = count == 1 ? 0.0 : static_cast<double>(k) / static_cast<double>(count - 1);
      const double v = spacing == "log" ? std::pow(10.0, std::log10(from) + s * (std::log10(to) - std::log10(from)))
                                        : from + s * (to - from);
      axis.values.push_back(k == 0 ? from : k == count - 1 ? to : round12(v));
    }
  } else {
    throw InputError(field, axis.where + ": expected a number, a list of numbers or a range {from, to, n, spacing}");
  }
  for (double v : axis.values)
    if (!std::isfinite(v)) throw InputError(field, axis.where + ": expected finite numbers");
  return axis;
}

// Seeds: an integer or a list of integers.
Axis read_seeds(const TomlTable& t) {
  const toml::node* n = t.get("seed");
  Axis axis;
  axis.where = t.where("seed");
  auto one = [&](const toml::node& e) {
    if (!e.is_integer() || *e.value<std::int64_t>() < 0)
      throw InputError(t.field("seed"), line_of(t.origin(), e) + ": expected a non-negative integer");
    axis.values.push_back(static_cast<double>(*e.value<std::int64_t>()));
  };
  if (const toml::array* a = n->as_array()) {
    if (a->empty()) throw InputError(t.field("seed"), axis.where + ": empty list; allowed: one or more integers");
    for (const auto& e : *a) one(e);
  } else {
    one(*n);
  }
  return axis;
}

// One point of a block before it becomes a configuration: each axis value, when the block gives it.
struct Point {
  std::optional<double> I, p_tilde, e_n, A_tilde, A2_over_p, Gamma, f_tilde, seed;
};

class Expander {
public:
  explicit Expander(SweepDesign& design) : d_(design) {}

  void block(const toml::table& table, const std::string& kind, std::size_t index,
             const std::map<std::string, KeyOrigin>& cell_where) {
    const std::string name = kind + "[" + std::to_string(index) + "]";
    const TomlTable t(&table, name, d_.origin);
    std::set<std::string> keys = axis_keys;
    for (const char* k : {"label", "cell", "Gamma_window", "f_tilde_max"}) keys.insert(k);
    t.allow(keys);
    DesignBlock b;
    b.kind = kind;
    b.line = table.source().begin.line;
    b.label = t.text("label").value_or(kind + "-" + std::to_string(index + 1));
    if (const toml::node* w = t.get("Gamma_window")) {
      const toml::array* a = w->as_array();
      if (!a || a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number())
        throw InputError(t.field("Gamma_window"), t.where("Gamma_window") + ": expected [low, high]");
      const double lo = number_of((*a)[0], t.field("Gamma_window"), t.where("Gamma_window")),
                   hi = number_of((*a)[1], t.field("Gamma_window"), t.where("Gamma_window"));
      if (!(lo > 0.0 && hi > lo && std::isfinite(hi)))
        throw InputError(t.field("Gamma_window"), t.where("Gamma_window") + ": got [" + rheology::format_number(lo) +
                                                      ", " + rheology::format_number(hi) +
                                                      "]; allowed: 0 < low < high");
      b.Gamma_window = std::array<double, 2>{lo, hi};
    }
    if (const auto m = t.number("f_tilde_max")) {
      if (!(*m > 0.0))
        throw InputError(t.field("f_tilde_max"), t.where("f_tilde_max") + ": got " + rheology::format_number(*m) +
                                                     "; allowed: > 0");
      b.f_tilde_max = *m;
    }
    if (t.has("A_tilde") && t.has("A2_over_p"))
      throw InputError(t.field("A2_over_p"), t.where("A2_over_p") +
                                                 ": given with A_tilde; allowed: A_tilde or A2_over_p, not both");
    // The block's own cell settings, over the fixed ones.
    base_ = d_.cell;
    where_ = cell_where;
    if (const toml::node* c = t.get("cell")) {
      if (!c->is_table()) throw InputError(t.field("cell"), t.where("cell") + ": expected a table {key = value}");
      read_cell(TomlTable(c->as_table(), name + ".cell", d_.origin), base_, where_);
    }
    std::map<std::string, Axis> axes;
    for (const auto& k : axis_keys)
      if (t.has(k.c_str())) axes[k] = k == "seed" ? read_seeds(t) : read_axis(t, k.c_str());
    for (const char* k : {"A2_over_p", "Gamma", "f_tilde"})
      if (axes.count(k))
        for (double v : axes[k].values)
          if (v < 0.0)
            throw InputError(t.field(k), axes[k].where + ": got " + rheology::format_number(v) + "; allowed: >= 0");
    block_index_ = d_.blocks.size();
    block_name_ = name;
    block_where_ = t.where();
    label_ = b.label;
    f_tilde_max_ = b.f_tilde_max;
    axis_where_.clear();
    for (const auto& [k, a] : axes) axis_where_[k] = a.where;
    points_ = 0;
    d_.blocks.push_back(b);
    if (kind == "grid")
      grid(axes);
    else
      list(t, axes);
    d_.blocks.back().points = points_;
  }

private:
  static std::vector<std::optional<double>> values_or_unset(const std::map<std::string, Axis>& axes, const char* k) {
    const auto it = axes.find(k);
    if (it == axes.end()) return {std::nullopt};
    return {it->second.values.begin(), it->second.values.end()};
  }

  // The cartesian product, one scan per (e_n, p_tilde, amplitude, I, seed): its vibration points innermost.
  void grid(const std::map<std::string, Axis>& axes) {
    const bool by_A2 = axes.count("A2_over_p") > 0;
    const auto amplitudes = values_or_unset(axes, by_A2 ? "A2_over_p" : "A_tilde");
    std::vector<std::pair<std::optional<double>, std::optional<double>>> vibrations;  // (Gamma, f_tilde)
    if (axes.count("Gamma"))
      for (double g : axes.at("Gamma").values) vibrations.emplace_back(g, std::nullopt);
    if (axes.count("f_tilde"))
      for (double f : axes.at("f_tilde").values) vibrations.emplace_back(std::nullopt, f);
    if (vibrations.empty()) vibrations.emplace_back(std::nullopt, std::nullopt);
    for (const auto& e_n : values_or_unset(axes, "e_n"))
      for (const auto& p : values_or_unset(axes, "p_tilde"))
        for (const auto& amplitude : amplitudes)
          for (const auto& I : values_or_unset(axes, "I"))
            for (const auto& seed : values_or_unset(axes, "seed")) {
              Scan scan;
              for (const auto& [Gamma, f_tilde] : vibrations) {
                Point pt;
                pt.e_n = e_n;
                pt.p_tilde = p;
                (by_A2 ? pt.A2_over_p : pt.A_tilde) = amplitude;
                pt.I = I;
                pt.seed = seed;
                pt.Gamma = Gamma;
                pt.f_tilde = f_tilde;
                const auto index = add(pt);
                if (!index) continue;
                const auto& run = d_.runs[*index];
                if (run.config.A_tilde <= 0.0) continue;  // no vibration: not part of a scan
                scan.block = block_index_;
                scan.e_n = run.config.e_n;
                scan.p_tilde = run.config.p_tilde;
                scan.A_tilde = run.config.A_tilde;
                scan.I = run.config.I;
                scan.seed = run.config.seed;
                scan.runs.push_back(*index);
              }
              if (!scan.runs.empty()) d_.scans.push_back(std::move(scan));
            }
  }

  // Explicit points: lists of one length, scalars apply to every point.
  void list(const TomlTable& t, const std::map<std::string, Axis>& axes) {
    if (axes.count("Gamma") && axes.count("f_tilde"))
      throw InputError(t.field("f_tilde"), t.where("f_tilde") +
                                               ": given with Gamma; allowed in a [[list]]: Gamma or f_tilde");
    std::size_t n = 1;
    std::string first;
    for (const auto& [k, a] : axes) {
      if (a.values.size() == 1) continue;
      if (n != 1 && a.values.size() != n)
        throw InputError(t.field(k.c_str()), a.where + ": " + std::to_string(a.values.size()) +
                                                 " values, but " + first + " has " + std::to_string(n) +
                                                 "; allowed: lists of one length (or single values)");
      if (n == 1) first = k;
      n = a.values.size();
    }
    auto at = [&](const char* k, std::size_t i) -> std::optional<double> {
      const auto it = axes.find(k);
      if (it == axes.end()) return std::nullopt;
      return it->second.values.size() == 1 ? it->second.values[0] : it->second.values[i];
    };
    for (std::size_t i = 0; i < n; ++i) {
      Point pt;
      pt.I = at("I", i);
      pt.p_tilde = at("p_tilde", i);
      pt.e_n = at("e_n", i);
      pt.A_tilde = at("A_tilde", i);
      pt.A2_over_p = at("A2_over_p", i);
      pt.Gamma = at("Gamma", i);
      pt.f_tilde = at("f_tilde", i);
      pt.seed = at("seed", i);
      add(pt);
    }
  }

  // Makes the point's configuration, checks it, and adds it (or merges it into an identical run).
  std::optional<std::size_t> add(const Point& pt) {
    ++points_;
    dem::ShearCellConfig c = base_;
    if (pt.I) c.I = *pt.I;
    if (pt.p_tilde) c.p_tilde = *pt.p_tilde;
    if (pt.e_n) c.e_n = *pt.e_n;
    if (pt.seed) c.seed = static_cast<std::uint64_t>(*pt.seed);
    if (pt.A_tilde) c.A_tilde = *pt.A_tilde;
    if (pt.A2_over_p)  // (a p_tilde <= 0 is refused by check() below)
      c.A_tilde = c.p_tilde > 0.0 ? round12(rheology::A_tilde_from_A2_over_p(*pt.A2_over_p, c.p_tilde)) : 0.0;
    if (pt.Gamma) {
      c.Gamma = *pt.Gamma;
      c.f_tilde.reset();
    }
    if (pt.f_tilde) {
      c.f_tilde = *pt.f_tilde;
      c.Gamma.reset();
    }
    if (c.A_tilde <= 0.0) {  // no vibration: the vibration axis does not apply
      c.A_tilde = 0.0;
      c.Gamma.reset();
      c.f_tilde.reset();
    }
    RunSpec run;
    run.config = c;
    run.A2_over_p = rheology::A2_over_p(c.A_tilde, c.p_tilde);
    if (c.A_tilde > 0.0 && c.Gamma) {
      run.Gamma = *c.Gamma;
      run.f_tilde = rheology::f_tilde_from_groups(*c.Gamma, c.A_tilde, c.p_tilde);
    } else if (c.A_tilde > 0.0 && c.f_tilde) {
      run.f_tilde = *c.f_tilde;
      run.Gamma = rheology::Gamma_from_groups(*c.f_tilde, c.A_tilde, c.p_tilde);
    }
    if (f_tilde_max_ && run.f_tilde > *f_tilde_max_) {
      d_.left_out.push_back({label_, describe(run),
                             "f_tilde = " + rheology::format_short(run.f_tilde) + " > f_tilde_max = " +
                                 rheology::format_number(*f_tilde_max_)});
      return std::nullopt;
    }
    check(c);
    run.name = run_name(c);
    if (const auto it = index_.find(run.name); it != index_.end()) {
      ++d_.duplicates;
      auto& labels = d_.runs[it->second].labels;
      if (std::find(labels.begin(), labels.end(), label_) == labels.end()) labels.push_back(label_);
      return it->second;
    }
    run.labels = {label_};
    index_[run.name] = d_.runs.size();
    d_.runs.push_back(std::move(run));
    return d_.runs.size() - 1;
  }

  // The shear cell's own checks, reported under the sweep file's key and line.
  void check(const dem::ShearCellConfig& c) const {
    try {
      c.validate();
    } catch (const std::invalid_argument& e) {
      std::string field, message = e.what();
      if (const auto* ie = dynamic_cast<const InputError*>(&e)) {
        field = ie->field();
        message = message.substr(std::min(message.size(), field.size() + 2));
      } else if (const auto colon = message.find(": "); colon != std::string::npos) {
        field = message.substr(0, colon);
        message = message.substr(colon + 2);
      }
      const std::string key = key_of_cli_field(field);
      std::string where = block_where_, name = block_name_ + "." + key;
      const std::string axis_key = key == "A_tilde" && axis_where_.count("A2_over_p") ? "A2_over_p" : key;
      if (axis_where_.count(axis_key)) {
        where = axis_where_.at(axis_key);
        name = block_name_ + "." + axis_key;
      } else if (where_.count(key)) {
        where = where_.at(key).where;
        name = where_.at(key).field;
      }
      throw InputError(name, where + ": " + message + " (block \"" + label_ + "\")");
    }
  }

  SweepDesign& d_;
  dem::ShearCellConfig base_;
  std::map<std::string, KeyOrigin> where_;
  std::map<std::string, std::string> axis_where_;
  std::map<std::string, std::size_t> index_;
  std::size_t block_index_ = 0, points_ = 0;
  std::string block_name_, block_where_, label_;
  std::optional<double> f_tilde_max_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------

std::string describe(const RunSpec& r) {
  const auto& c = r.config;
  std::string s = "e_n " + short_number(c.e_n) + ", p_tilde " + short_number(c.p_tilde) + ", I " + short_number(c.I);
  if (c.A_tilde > 0.0)
    s += ", A_tilde " + short_number(c.A_tilde) + " (A2_over_p " + short_number(r.A2_over_p) + "), Gamma " +
         short_number(r.Gamma) + ", f_tilde " + short_number(r.f_tilde);
  else
    s += ", no vibration";
  return s + ", seed " + std::to_string(c.seed);
}

std::string canonical_text(const dem::ShearCellConfig& c) {
  auto num = [](double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    return std::string(b);
  };
  auto opt = [&num](const std::optional<double>& v) { return v ? num(*v) : std::string("none"); };
  std::ostringstream o;
  o << "vibrheo-run-1\n"
    << "I=" << num(c.I) << "\np_tilde=" << num(c.p_tilde) << "\ne_n=" << num(c.e_n) << "\nA_tilde=" << num(c.A_tilde)
    << "\nGamma=" << opt(c.Gamma) << "\nf_tilde=" << opt(c.f_tilde) << "\nmu_g=" << num(c.mu_g)
    << "\nn_particles=" << c.n_particles << "\nL=" << num(c.L) << "\nstrain=" << num(c.strain) << "\nseed=" << c.seed
    << "\ncontact=" << c.contact << "\ndamping=" << c.damping << "\nsteps_per_collision=" << num(c.steps_per_collision)
    << "\nskin=" << num(c.skin) << "\npolydispersity=" << num(c.polydispersity)
    << "\ndiameter_cut=" << num(c.diameter_cut) << "\nwall_spacing=" << num(c.wall_spacing)
    << "\ntop_wall_mass=" << opt(c.top_wall_mass) << "\nsamples_per_strain=" << num(c.samples_per_strain)
    << "\nmax_overlap=" << num(c.max_overlap) << "\ninitial_solid_fraction=" << num(c.initial_solid_fraction)
    << "\npreparation_drag=" << num(c.preparation_drag) << "\npreparation_max_time=" << num(c.preparation_max_time)
    << "\n";
  return o.str();
}

std::string run_name(const dem::ShearCellConfig& c) {
  const std::uint64_t h = rheology::Fnv1a().add(canonical_text(c)).value();
  std::string name = "en" + short_number(c.e_n) + "_p" + short_number(c.p_tilde) + "_I" + short_number(c.I) + "_A" +
                     short_number(c.A_tilde);
  if (c.A_tilde > 0.0 && c.Gamma) name += "_G" + short_number(*c.Gamma);
  if (c.A_tilde > 0.0 && c.f_tilde) name += "_F" + short_number(*c.f_tilde);
  name += "_s" + std::to_string(c.seed);
  char hash[16];
  std::snprintf(hash, sizeof hash, "%012" PRIx64, static_cast<std::uint64_t>(h & 0xffffffffffffu));
  return name + "_" + hash;
}

namespace {

// [sweep] known: a dataset file or a list of them, relative to the sweep file's folder, each a regular file.
std::vector<std::string> known_datasets(const TomlTable& sweep) {
  std::vector<std::string> out;
  const toml::node* n = sweep.get("known");
  if (!n) return out;
  const std::string allowed = "allowed: a dataset file (vibrheo dataset build) or a list of them, relative to the "
                              "sweep file's folder";
  std::vector<std::pair<std::string, const toml::node*>> given;
  if (n->is_string()) {
    given.emplace_back(*n->value<std::string>(), n);
  } else if (const auto* a = n->as_array()) {
    for (const auto& e : *a) {
      if (!e.is_string()) throw InputError("sweep.known", line_of(sweep.origin(), e) + ": expected a string; " + allowed);
      given.emplace_back(*e.value<std::string>(), &e);
    }
  } else {
    throw InputError("sweep.known", sweep.where("known") + ": expected a string or a list of strings; " + allowed);
  }
  const std::filesystem::path base = std::filesystem::path(sweep.origin()).parent_path();
  for (const auto& [file, node] : given) {
    std::filesystem::path p(file);
    if (p.is_relative()) p = base / p;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec))
      throw InputError("sweep.known", line_of(sweep.origin(), *node) + ": '" + p.string() +
                                          (std::filesystem::exists(p, ec) ? "' is not a regular file; " : "' does not exist; ") +
                                          allowed);
    out.push_back(p.lexically_normal().string());
  }
  return out;
}

}  // namespace

SweepDesign parse_sweep(const std::string& text, const std::string& origin) {
  toml::table root;
  root = rheology::parse_toml(text, origin, "sweep file");
  SweepDesign d;
  d.origin = origin;
  d.source_text = text;
  const std::set<std::string> tables{"sweep", "cell", "grid", "list"};
  for (const auto& [key, node] : root) {
    const std::string k(key.str());
    if (!tables.count(k))
      throw InputError(k, line_of(origin, node) + ": unknown key; allowed at the top: [sweep], [cell], [[grid]], "
                                                  "[[list]]");
    if ((k == "sweep" || k == "cell") && !node.is_table())
      throw InputError(k, line_of(origin, node) + ": expected a table [" + k + "]");
    if ((k == "grid" || k == "list") && !node.is_array_of_tables())
      throw InputError(k, line_of(origin, node) + ": expected design blocks [[" + k + "]]");
  }

  const TomlTable sweep(root["sweep"].as_table(), "sweep", origin);
  sweep.allow({"name", "checkpoint_every", "particle_steps_per_s", "known"});
  d.settings.known = known_datasets(sweep);
  d.settings.name = sweep.text("name").value_or("");
  if (const auto v = sweep.number("checkpoint_every")) {
    if (!(*v > 0.0))
      throw InputError("sweep.checkpoint_every", sweep.where("checkpoint_every") + ": got " +
                                                     rheology::format_number(*v) + "; allowed: > 0 (strain)");
    d.settings.checkpoint_every = *v;
  }
  if (const auto v = sweep.number("particle_steps_per_s")) {
    if (!(*v > 0.0))
      throw InputError("sweep.particle_steps_per_s", sweep.where("particle_steps_per_s") + ": got " +
                                                         rheology::format_number(*v) + "; allowed: > 0");
    d.settings.particle_steps_per_s = *v;
  }

  std::map<std::string, KeyOrigin> cell_where;
  read_cell(TomlTable(root["cell"].as_table(), "cell", origin), d.cell, cell_where);

  // The blocks in the order of the file, [[grid]] and [[list]] interleaved as written.
  struct BlockRef {
    std::size_t line;
    const char* kind;
    std::size_t index;
    const toml::table* table;
  };
  std::vector<BlockRef> refs;
  for (const char* kind : {"grid", "list"}) {
    const toml::array* blocks = root[kind].as_array();
    if (!blocks) continue;
    std::size_t index = 0;
    for (const auto& b : *blocks) refs.push_back({b.source().begin.line, kind, index++, b.as_table()});
  }
  std::stable_sort(refs.begin(), refs.end(), [](const BlockRef& a, const BlockRef& b) { return a.line < b.line; });
  Expander expand(d);
  for (const auto& r : refs) expand.block(*r.table, r.kind, r.index, cell_where);
  if (refs.empty()) {
    // No design block: the fixed settings are the one run.
    toml::table only;
    only.insert("label", "cell");
    expand.block(only, "grid", 0, cell_where);
  }
  if (d.runs.empty())
    throw InputError("grid", origin + ": the design has no runs (every point was left out: see f_tilde_max)");
  return d;
}

SweepDesign read_sweep_file(const std::string& path) {
  return parse_sweep(rheology::read_text_file("config", path, "sweep file (TOML)"), path);
}

RunCost estimate_cost(const RunSpec& run, double particle_steps_per_s) {
  const dem::ShearCell cell(run.config);  // builds the cell: every check, the time step's included
  RunCost cost;
  cost.steps = static_cast<std::int64_t>(std::ceil(run.config.strain / run.config.I / cell.dt()));
  cost.particles = cell.simulation().particles().size();
  cost.particle_steps = static_cast<double>(cost.steps) * static_cast<double>(cost.particles);
  cost.core_seconds = cost.particle_steps / particle_steps_per_s;
  return cost;
}

DesignCost estimate_cost(const SweepDesign& design) {
  DesignCost total;
  for (const auto& run : design.runs) {
    try {
      total.runs.push_back(estimate_cost(run, design.settings.particle_steps_per_s));
    } catch (const std::invalid_argument& e) {  // the cell's own checks (time step, vibration period)
      throw std::invalid_argument(std::string(e.what()) + " (run " + run.name + ": " + describe(run) + ")");
    }
    total.particle_steps += total.runs.back().particle_steps;
    total.core_seconds += total.runs.back().core_seconds;
  }
  return total;
}

ScanCoverage scan_coverage(const SweepDesign& design, const Scan& scan) {
  ScanCoverage c;
  c.Gamma_at_f_tilde_1 = rheology::Gamma_from_groups(1.0, scan.A_tilde, scan.p_tilde);
  const auto& window = design.blocks.at(scan.block).Gamma_window;
  bool below = false, above = false;
  for (const auto i : scan.runs) {
    const auto& r = design.runs.at(i);
    below = below || r.f_tilde < 1.0;
    above = above || r.f_tilde > 1.0;
    const bool inside = !window || (r.Gamma >= (*window)[0] && r.Gamma <= (*window)[1]);
    if (!inside) continue;
    ++c.in_window;
    if (r.f_tilde < 1.0) c.below_1_in_window = true;
  }
  c.crosses_1 = below && above;
  return c;
}

}  // namespace vibrheo::calibration
