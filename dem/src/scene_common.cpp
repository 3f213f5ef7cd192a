#include "scene_common.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <stdexcept>
#include <unistd.h>

#include "binary_io.hpp"
#include "vibrheo/dem/shear_cell.hpp"
#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/fnv1a.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::dem::scene {

namespace {
[[noreturn]] void bad(const std::string& field, const std::string& message) {
  throw std::invalid_argument(field + ": " + message);
}
}  // namespace

void validate_grain_settings(const GrainSettings& s) {
  rheology::require_in_interval("en", s.e_n, 0.0, false, 1.0, true);
  rheology::require_in_interval("mu-g", s.mu_g, 0.0, true, 10.0, true);
  require_contact_part("contact", s.contact, normal_model_names());
  if (!s.damping.empty()) require_contact_part("damping", s.damping, damping_model_names());
  rheology::require_in_interval("steps-per-collision", s.steps_per_collision, 1.0, true, 1e5, true);
  rheology::require_in_interval("skin", s.skin, 0.01, true, 2.0, true);
  rheology::require_in_interval("polydispersity", s.polydispersity, 0.0, true, 0.3, true);
  rheology::require_in_interval("diameter-cut", s.diameter_cut, 0.5, true, 4.0, true);
  if (s.polydispersity * s.diameter_cut >= 0.6)
    bad("diameter-cut", "diameters must stay above 0.4 d: polydispersity * diameter-cut < 0.6");
  rheology::require_in_interval("wall-spacing", s.wall_spacing, 0.3, true, 1.0, true);
  rheology::require_in_interval("max-overlap", s.max_overlap, 0.01, true, 1.0, true);
  rheology::require_in_interval("initial-solid-fraction", s.initial_solid_fraction, 0.01, true, 0.35, true);
  rheology::require_in_interval("preparation-drag", s.preparation_drag, 0.0, true, 1e3, true);
  rheology::require_in_interval("preparation-max-time", s.preparation_max_time, 1.0, true, 1e6, true);
}

void validate_vibration(double A_tilde, const std::string& acceleration_name, const std::optional<double>& acceleration,
                        double acceleration_max, const std::optional<double>& f_tilde) {
  rheology::require_in_interval("A-tilde", A_tilde, 0.0, true, 10.0, true);
  const std::string& a = acceleration_name;
  if (acceleration && f_tilde) bad(a, "given with f-tilde; allowed: " + a + " or f-tilde, not both");
  if (A_tilde > 0.0 && !acceleration && !f_tilde)
    bad(a, "missing; allowed: " + a + " or f-tilde, one of them, with A-tilde > 0");
  if (A_tilde > 0.0) {
    if (acceleration) rheology::require_in_interval(a, *acceleration, 0.0, false, acceleration_max, true);
    if (f_tilde) rheology::require_in_interval("f-tilde", *f_tilde, 0.0, false, 10.0, true);
  } else {
    // A frequency group without an amplitude would be silently ignored: refuse it.
    if (acceleration && *acceleration != 0.0)
      bad(a, "got " + rheology::format_number(*acceleration) +
                 " with A-tilde = 0 (no vibration); allowed: with A-tilde > 0");
    if (f_tilde && *f_tilde != 0.0)
      bad("f-tilde", "got " + rheology::format_number(*f_tilde) +
                         " with A-tilde = 0 (no vibration); allowed: with A-tilde > 0");
  }
}

void require_memory(const std::string& field, const std::string& got, double grains) {
  // ~420 bytes a grain measured (particles, neighbour list, cells; 2000 - 20 000 grains, skin 0.3 d), 500
  // taken, against this machine's physical memory.
  constexpr double bytes_per_grain = 500.0;
  const double physical = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGE_SIZE));
  if (physical > 0.0 && grains * bytes_per_grain > physical) {
    char msg[320];
    std::snprintf(msg, sizeof msg,
                  "got %s: needs about %.1f GiB (%.0f bytes a grain), this machine has %.1f GiB; allowed: at most "
                  "%.3g grains here",
                  got.c_str(), grains * bytes_per_grain / 1073741824.0, bytes_per_grain, physical / 1073741824.0,
                  physical / bytes_per_grain);
    bad(field, msg);
  }
}

std::unique_ptr<ContactModel> grain_contact_model(const std::string& contact, const std::string& damping, double E,
                                                  double e_n, double mu_g) {
  ContactModelSpec spec;
  spec.normal = contact;
  spec.damping = damping_or_default(contact, damping);
  spec.tangential = mu_g > 0.0 ? "cundall_strack" : "none";
  spec.E = E;
  spec.e_n = e_n;
  spec.d_mean = 1.0;
  spec.m_mean = packing::sphere_mass(1.0);
  spec.mu_g = mu_g;
  return make_contact_model(spec);
}

TimeStep choose_time_step(const ContactModel& model, double d_min, double v_ref, double steps_per_collision,
                          double f, double E) {
  // The stiffest, lightest pair: two grains of the smallest diameter (m_eff = m / 2, R* = d / 4).
  const double m_light = packing::sphere_mass(d_min) / 2.0;
  const auto scales = model.time_scales(m_light, 0.25 * d_min, v_ref);
  TimeStep ts;
  ts.collision_time = scales.collision_time;
  ts.dt = ts.collision_time / steps_per_collision;
  if (ts.dt > scales.stability_limit)
    throw std::invalid_argument("steps-per-collision: dt = t_c / " + std::to_string(steps_per_collision) + " = " +
                                std::to_string(ts.dt) + " exceeds the stability limit " +
                                std::to_string(scales.stability_limit) + " of velocity Verlet for the stiffest, " +
                                "lightest pair; allowed: steps-per-collision >= " +
                                std::to_string(ts.collision_time / scales.stability_limit));
  if (f > 0.0 && 1.0 / f < 20.0 * ts.dt)
    throw std::invalid_argument("f-tilde: the vibration period 1/f = " + std::to_string(1.0 / f) +
                                " is shorter than 20 time steps (dt = " + std::to_string(ts.dt) +
                                "); allowed: f_tilde below ~" +
                                std::to_string(2.0 * std::numbers::pi * std::sqrt(1.0 / E) / (20.0 * ts.dt)));
  return ts;
}

RigidWall add_wall(ParticleSystem& p, const std::vector<packing::WallParticle>& layout, const std::string& name,
                   std::int32_t body, double Z) {
  RigidWall wall;
  wall.name = name;
  wall.first = p.size();
  wall.count = layout.size();
  wall.Z = Z;
  double mass = 0.0;
  for (const auto& q : layout) {
    p.add(q.ox, q.oy, Z + q.oz, 0.5 * q.d, packing::sphere_mass(q.d), body);
    wall.ox.push_back(q.ox);
    wall.oy.push_back(q.oy);
    wall.oz.push_back(q.oz);
    mass += packing::sphere_mass(q.d);
  }
  wall.Z0 = Z;
  wall.mass = mass;
  return wall;
}

std::string where(const Simulation& sim, const char* phase) {
  return std::string(phase) + ", step " + std::to_string(sim.steps()) + ", t = " + std::to_string(sim.time());
}

void check_grains(const Simulation& sim, double max_overlap, double ke_limit, const std::string& where,
                  const std::string& overlap_hint) {
  const auto& st = sim.contact_stats();
  if (st.max_overlap > max_overlap)
    throw BlowUp(where + ": overlap " + std::to_string(st.max_overlap) + " d at particle " +
                 std::to_string(st.max_overlap_particle) + " exceeds max-overlap = " + std::to_string(max_overlap) +
                 " d (" + overlap_hint + ")");
  const auto& q = sim.particles();
  for (std::size_t i = 0; i < q.n_free; ++i)
    if (!std::isfinite(q.x[i] + q.y[i] + q.z[i] + q.vx[i] + q.vy[i] + q.vz[i]))
      throw BlowUp(where + ": particle " + std::to_string(q.id[i]) + " has a non-finite position or velocity");
  const double ke_per_grain = sim.kinetic_energy() / static_cast<double>(q.n_free);
  if (!(ke_per_grain < ke_limit))
    throw BlowUp(where + ": kinetic energy per grain " + std::to_string(ke_per_grain) + " grew beyond " +
                 std::to_string(ke_limit) + " with no input to explain it (numerical instability)");
}

std::string field_text(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string field_text(const std::optional<double>& v) { return v ? field_text(*v) : std::string("none"); }

void put_fields(std::ostream& out, const ConfigFields& fields) {
  binary::put<std::uint64_t>(out, fields.size());
  for (const auto& [k, v] : fields) {
    binary::put(out, k);
    binary::put(out, v);
  }
}

void check_fields(std::istream& in, const ConfigFields& expected) {
  std::uint64_t n = 0;
  binary::get(in, n);
  if (n != expected.size()) throw std::runtime_error("written by another version of vibrheo");
  for (const auto& [key, value] : expected) {
    std::string k, v;
    binary::get(in, k);
    binary::get(in, v);
    if (k != key || v != value)
      throw std::runtime_error("was written for " + k + " = " + v + ", this run has " + key + " = " + value);
  }
}

void write_checkpoint_file(const std::string& path, const std::string& magic, const std::string& body) {
  rheology::remove_stale_temporaries(path);
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const std::uint64_t checksum = rheology::Fnv1a().add(body).value();
  {
    std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
    file.write(magic.c_str(), static_cast<std::streamsize>(magic.size() + 1));  // with its terminating NUL
    file.write(body.data(), static_cast<std::streamsize>(body.size()));
    binary::put(file, checksum);
    file.flush();
    if (!file) {
      file.close();
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error("cannot write checkpoint " + tmp);
    }
  }
  std::filesystem::rename(tmp, path);
}

std::string read_checkpoint_bytes(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error("resume: cannot open checkpoint " + path);
  return std::string((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
}

std::string checkpoint_body(const std::string& bytes, const std::string& path, const std::string& magic,
                            const std::string& what) {
  if (bytes.size() < magic.size() + 1 || bytes.compare(0, magic.size() + 1, magic.c_str(), magic.size() + 1) != 0)
    throw std::runtime_error("resume: " + path + " is not a vibrheo " + what + " checkpoint (or is corrupt)");
  std::string body = bytes.substr(magic.size() + 1);
  std::uint64_t stored = 0;
  if (body.size() < sizeof stored) throw std::runtime_error("resume: checkpoint " + path + " is truncated (no checksum)");
  std::memcpy(&stored, body.data() + body.size() - sizeof stored, sizeof stored);
  body.resize(body.size() - sizeof stored);
  if (rheology::Fnv1a().add(body).value() != stored)
    throw std::runtime_error("resume: checkpoint " + path +
                             " fails its checksum (corrupt: a changed or truncated file); delete it to start the run again");
  return body;
}

}  // namespace vibrheo::dem::scene
