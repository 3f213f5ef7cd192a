#include "vibrheo/calibration/sweep_runner.hpp"

#include <fcntl.h>
#include <sched.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "record_info.hpp"
#include "vibrheo/calibration/known_runs.hpp"
#include "vibrheo/dem/hdf5_file.hpp"
#include "vibrheo/dem/lammps_engine.hpp"
#include "vibrheo/dem/lammps_export.hpp"
#include "vibrheo/dem/run_record.hpp"
#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/file_lock.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::calibration {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

// ---------------------------------------------------------------------------------------------
// Process-level facts.

MpiShare detect_mpi_share(const std::function<const char*(const char*)>& lookup) {
  auto get = [&](const char* name) -> const char* { return lookup ? lookup(name) : std::getenv(name); };
  auto parse = [](const char* name, const char* text, int lo) {
    char* end = nullptr;
    const long v = std::strtol(text, &end, 10);
    if (*text == '\0' || *end != '\0' || v < lo || v > 1000000)
      throw rheology::InputError(name, std::string("got '") + text + "'; allowed: an integer in [" +
                                           std::to_string(lo) + ", 1000000]");
    return static_cast<int>(v);
  };
  for (const auto& [size_var, rank_var] : {std::pair{"OMPI_COMM_WORLD_SIZE", "OMPI_COMM_WORLD_RANK"},
                                           std::pair{"PMI_SIZE", "PMI_RANK"}}) {
    const char* size = get(size_var);
    const char* rank = get(rank_var);
    if (!size || !rank) continue;
    MpiShare share;
    share.size = parse(size_var, size, 1);
    share.rank = parse(rank_var, rank, 0);
    if (share.rank >= share.size)
      throw rheology::InputError(rank_var, std::string("got ") + rank + " with " + size_var + " = " + size +
                                               "; allowed: rank < size");
    share.source = std::string(rank_var) + "/" + size_var;
    return share;
  }
  return {};
}

int available_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return 1;
  return std::max(1, CPU_COUNT(&set));
}

const char* to_string(RunState state) {
  switch (state) {
    case RunState::done: return "done";
    case RunState::failed: return "failed";
    case RunState::pending: return "pending";
  }
  return "?";
}

namespace {

struct RunPaths {
  fs::path record, checkpoint, failed, lock;
  fs::path lammps;  ///< the LAMMPS engine's folder of the run (deck, data file, log, series)
};

RunPaths paths_of(const fs::path& runs, const std::string& name) {
  return {runs / (name + ".h5"), runs / (name + ".checkpoint"), runs / (name + ".failed.json"),
          runs / (name + ".lock"), runs / (name + ".lammps")};
}

// A run's lock: two processes never run the same run.
using RunLock = rheology::FileLock;

// The status of one run, read from the directory (the caller serialises HDF5).
RunStatus read_status(const RunPaths& p) {
  RunStatus s;
  std::error_code ec;
  s.has_checkpoint = fs::exists(p.checkpoint, ec);
  if (fs::exists(p.record, ec)) {
    try {
      const auto info = detail::read_record_info(p.record.string());
      s.state = RunState::done;
      s.mu = info.record.summary.mu;
      s.mu_stderr = info.record.summary.mu_stderr;
      s.core_seconds = info.core_seconds();
      s.particle_steps = info.particle_steps();
      return s;
    } catch (const std::exception&) {
      // Unreadable: not done (the runner sets it aside and runs it again).
    }
  }
  if (fs::exists(p.failed, ec)) {
    s.state = RunState::failed;
    try {
      std::ifstream in(p.failed);
      const auto j = nlohmann::json::parse(in);
      s.diagnosis = j.value("diagnosis", "");
    } catch (const std::exception&) {
      s.diagnosis = "(unreadable failure record)";
    }
  }
  return s;
}

void count(SweepStatus& st) {
  st.done = st.failed = st.pending = st.known = 0;
  st.core_seconds = st.particle_steps = 0.0;
  for (const auto& r : st.runs) {
    if (r.state == RunState::done) ++st.done;
    if (r.state == RunState::done && !r.known_from.empty()) ++st.known;
    if (r.state == RunState::failed) ++st.failed;
    if (r.state == RunState::pending) ++st.pending;
    st.core_seconds += r.core_seconds;
    st.particle_steps += r.particle_steps;
  }
}

ordered_json config_json(const dem::ShearCellConfig& c) {
  auto opt = [](const std::optional<double>& v) { return v ? ordered_json(*v) : ordered_json(nullptr); };
  return {{"I", c.I},
          {"p_tilde", c.p_tilde},
          {"e_n", c.e_n},
          {"A_tilde", c.A_tilde},
          {"Gamma", opt(c.Gamma)},
          {"f_tilde", opt(c.f_tilde)},
          {"mu_g", c.mu_g},
          {"n_particles", c.n_particles},
          {"L", c.L},
          {"strain", c.strain},
          {"seed", c.seed},
          {"contact", c.contact},
          {"damping", c.damping},
          {"steps_per_collision", c.steps_per_collision},
          {"skin", c.skin},
          {"polydispersity", c.polydispersity},
          {"diameter_cut", c.diameter_cut},
          {"wall_spacing", c.wall_spacing},
          {"top_wall_mass", opt(c.top_wall_mass)},
          {"samples_per_strain", c.samples_per_strain},
          {"max_overlap", c.max_overlap},
          {"initial_solid_fraction", c.initial_solid_fraction},
          {"preparation_drag", c.preparation_drag},
          {"preparation_max_time", c.preparation_max_time}};
}

const char* vibration_input(const dem::ShearCellConfig& c) {
  if (c.A_tilde <= 0.0) return "none";
  return c.Gamma ? "Gamma" : "f_tilde";
}

// Relative cost for ordering and the ETA: steps x particles, with dt ~ t_c ~ sqrt(p_tilde) (linear springs).
double weight(const dem::ShearCellConfig& c) {
  return c.strain * c.steps_per_collision * static_cast<double>(c.n_particles) / (c.I * std::sqrt(c.p_tilde));
}

const char* kind_of(const std::exception& e) {
  if (dynamic_cast<const dem::BlowUp*>(&e)) return "blow-up";
  if (dynamic_cast<const dem::Fluidised*>(&e)) return "fluidised";
  if (dynamic_cast<const std::invalid_argument*>(&e)) return "bad input";
  if (dynamic_cast<const dem::h5::Error*>(&e)) return "record";
  if (dynamic_cast<const dem::LammpsError*>(&e)) return "lammps";
  return "error";
}

// Not a failure: with --emit-jobs the LAMMPS engine writes the run's deck and stops there.
struct EmittedOnly : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace

SweepStatus scan_status(const SweepDesign& design, const std::string& out_dir) {
  const fs::path runs = fs::path(out_dir) / "runs";
  const KnownRuns known(design.settings.known);
  SweepStatus st;
  st.runs.reserve(design.runs.size());
  for (const auto& r : design.runs) {
    RunStatus s = out_dir.empty() ? RunStatus{} : read_status(paths_of(runs, r.name));
    if (s.state != RunState::done && !known.empty()) {
      const auto m = known.find(r, design.settings.rerun_without_profiles);
      if (m.row) {
        s = RunStatus{};
        s.state = RunState::done;
        s.mu = m.row->mu;
        s.mu_stderr = m.row->mu_stderr;
        s.core_seconds = m.row->wall_s + m.row->preparation_wall_s;
        s.particle_steps = m.row->particle_steps;
        s.known_from = m.dataset;
      } else {
        s.known_mismatch = m.mismatch;
      }
    }
    st.runs.push_back(std::move(s));
  }
  count(st);
  return st;
}

void write_sweep_json(const SweepDesign& design, const SweepStatus& status, const std::string& out_dir) {
  ordered_json j;
  j["format"] = "vibrheo-sweep-1";
  j["name"] = design.settings.name;
  j["sweep_file"] = design.origin;
  j["code_version"] = dem::code_version();
  j["settings"] = {{"checkpoint_every", design.settings.checkpoint_every},
                   {"particle_steps_per_s", design.settings.particle_steps_per_s}};
  j["known"] = design.settings.known;
  j["status"] = {{"total", design.runs.size()},
                 {"done", status.done},
                 {"known", status.known},
                 {"failed", status.failed},
                 {"pending", status.pending},
                 {"core_seconds", status.core_seconds},
                 {"core_hours", status.core_seconds / 3600.0},
                 {"particle_steps", status.particle_steps}};
  ordered_json design_j;
  design_j["cell"] = config_json(design.cell);
  ordered_json blocks = ordered_json::array();
  for (const auto& b : design.blocks) {
    ordered_json bj = {{"kind", b.kind}, {"label", b.label}, {"line", b.line}, {"points", b.points}};
    if (b.Gamma_window) bj["Gamma_window"] = {(*b.Gamma_window)[0], (*b.Gamma_window)[1]};
    if (b.f_tilde_max) bj["f_tilde_max"] = *b.f_tilde_max;
    blocks.push_back(bj);
  }
  design_j["blocks"] = blocks;
  design_j["duplicates_merged"] = design.duplicates;
  ordered_json left = ordered_json::array();
  for (const auto& l : design.left_out)
    left.push_back({{"block", l.block_label}, {"point", l.description}, {"reason", l.reason}});
  design_j["left_out"] = left;
  ordered_json scans = ordered_json::array();
  for (const auto& s : design.scans) {
    ordered_json names = ordered_json::array();
    for (auto i : s.runs) names.push_back(design.runs[i].name);
    scans.push_back({{"block", design.blocks[s.block].label},
                     {"e_n", s.e_n},
                     {"p_tilde", s.p_tilde},
                     {"A_tilde", s.A_tilde},
                     {"I", s.I},
                     {"seed", s.seed},
                     {"runs", names}});
  }
  design_j["scans"] = scans;
  design_j["sweep_file_text"] = design.source_text;
  j["design"] = design_j;
  ordered_json runs = ordered_json::array();
  for (std::size_t i = 0; i < design.runs.size(); ++i) {
    const auto& r = design.runs[i];
    const auto& s = status.runs.at(i);
    ordered_json rj = {{"name", r.name},
                       {"labels", r.labels},
                       {"I", r.config.I},
                       {"p_tilde", r.config.p_tilde},
                       {"e_n", r.config.e_n},
                       {"A_tilde", r.config.A_tilde},
                       {"A2_over_p", r.A2_over_p},
                       {"Gamma", r.Gamma},
                       {"f_tilde", r.f_tilde},
                       {"vibration_input", vibration_input(r.config)},
                       {"seed", r.config.seed},
                       {"state", to_string(s.state)}};
    if (s.state == RunState::done) {
      rj["mu"] = s.mu;
      rj["mu_stderr"] = s.mu_stderr;
      rj["core_seconds"] = s.core_seconds;
      if (!s.known_from.empty()) rj["known_from"] = s.known_from;
    }
    if (!s.known_mismatch.empty()) rj["known_mismatch"] = s.known_mismatch;
    if (s.state == RunState::pending) rj["checkpoint"] = s.has_checkpoint;
    if (s.state == RunState::failed) rj["diagnosis"] = s.diagnosis;
    runs.push_back(rj);
  }
  j["runs"] = runs;
  // Atomic, and safe when several ranks (possibly on several hosts sharing the folder) write it: each
  // writes its own file completely, then renames it over sweep.json.
  const fs::path dir(out_dir);
  char host[256] = "host";
  ::gethostname(host, sizeof host - 1);
  host[sizeof host - 1] = '\0';
  const fs::path mine = dir / (".sweep.json." + std::string(host) + "." + std::to_string(::getpid()));
  rheology::write_file_atomically(mine.string(), j.dump(2) + "\n");
  fs::rename(mine, dir / "sweep.json");
}

// ---------------------------------------------------------------------------------------------
// The runner.

namespace {

class Runner {
public:
  Runner(const SweepDesign& design, const SweepOptions& options)
      : design_(design), options_(options), runs_dir_(fs::path(options.out_dir) / "runs") {}

  SweepResult run() {
    fs::create_directories(runs_dir_);
    const auto& share = options_.share;
    std::vector<std::size_t> asked;
    if (options_.runs) {
      asked = *options_.runs;
    } else {
      for (std::size_t i = 0; i < design_.runs.size(); ++i) asked.push_back(i);
    }
    for (const auto i : asked)
      if (static_cast<int>(i % static_cast<std::size_t>(share.size)) == share.rank) mine_.push_back(i);
    result_.share_total = mine_.size();
    {
      const std::lock_guard hdf5(hdf5_);
      status_ = scan_status(design_, options_.out_dir);
    }
    write_json();
    // Longest first (the pool ends together), then in design order; or the design's order alone.
    order_ = mine_;
    if (!options_.design_order)
      std::stable_sort(order_.begin(), order_.end(), [&](std::size_t a, std::size_t b) {
        return weight(design_.runs[a].config) > weight(design_.runs[b].config);
      });
    for (auto i : mine_) {
      const auto state = status_.runs[i].state;
      if (state == RunState::done) ++done_before_;
      if (state == RunState::failed && !options_.retry_failed) ++failed_before_;
      if (state == RunState::pending || (state == RunState::failed && options_.retry_failed))
        work_total_ += weight(design_.runs[i].config);
    }
    const int workers = std::max(1, options_.workers > 0 ? options_.workers : available_cpus());
    slots_.resize(static_cast<std::size_t>(workers));
    t0_ = std::chrono::steady_clock::now();
    std::thread monitor;
    if (options_.progress) monitor = std::thread([this] { monitor_loop(); });
    {
      std::vector<std::thread> pool;
      for (int w = 0; w < workers; ++w) pool.emplace_back([this, w] { worker(static_cast<std::size_t>(w)); });
      for (auto& t : pool) t.join();
    }
    {
      const std::lock_guard lock(state_);
      finished_ = true;
    }
    wake_.notify_all();
    if (monitor.joinable()) monitor.join();
    if (options_.progress) options_.progress(snapshot());
    {
      const std::lock_guard hdf5(hdf5_);
      result_.status = scan_status(design_, options_.out_dir);  // the whole sweep, other processes' runs too
    }
    {
      const std::lock_guard lock(state_);
      status_ = result_.status;
    }
    write_json();
    if (!emitted_.empty()) write_job_array();
    result_.share_complete = true;
    for (auto i : mine_)
      if (result_.status.runs[i].state != RunState::done) result_.share_complete = false;
    return result_;
  }

private:
  // --emit-jobs: DIR/runs.txt lists the emitted runs' LAMMPS folders, one a line, and DIR/lammps-array.sh runs
  // line N (a job array's task id: SLURM_ARRAY_TASK_ID, PBS_ARRAY_INDEX, SGE_TASK_ID, or its first argument),
  // or every line in turn without one. The sweep run again afterwards collects what LAMMPS wrote.
  void write_job_array() {
    const fs::path dir = fs::absolute(options_.emit_jobs_dir);
    fs::create_directories(dir);
    std::sort(emitted_.begin(), emitted_.end());
    std::string list;
    for (const auto& name : emitted_) list += fs::absolute(paths_of(runs_dir_, name).lammps).string() + "\n";
    rheology::write_file_atomically((dir / "runs.txt").string(), list);
    const std::string script =
        "#!/bin/sh\n"
        "# LAMMPS runs of the vibrheo sweep " + design_.settings.name + " (" + std::to_string(emitted_.size()) + " runs).\n"
        "# As a job array: sbatch --array=1-" + std::to_string(emitted_.size()) + " " + (dir / "lammps-array.sh").string() +
        "\n# (or qsub -J / -t 1-" + std::to_string(emitted_.size()) + "); by hand: sh lammps-array.sh [N]. Then run the same\n"
        "# `vibrheo sweep --engine lammps` again: it collects the finished runs into their records.\n"
        "set -e\n"
        "list='" + (dir / "runs.txt").string() + "'\n"
        "lmp_command=${LMP:-'" + options_.lammps_command + "'}\n"
        "n=${SLURM_ARRAY_TASK_ID:-${PBS_ARRAY_INDEX:-${SGE_TASK_ID:-$1}}}\n"
        "run_one() { (cd \"$1\" && $lmp_command -in in.shear -log log.lammps -screen none > lmp.out 2>&1); }\n"
        "if [ -n \"$n\" ]; then run_one \"$(sed -n \"${n}p\" \"$list\")\"; else\n"
        "  while read -r d; do run_one \"$d\"; done < \"$list\"; fi\n";
    const fs::path path = dir / "lammps-array.sh";
    rheology::write_file_atomically(path.string(), script);
    fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add);
  }

  struct Slot {
    bool active = false;
    std::string name;
    double strain = 0.0, strain_start = 0.0, strain_total = 0.0, weight = 0.0;
  };

  struct Attempt {
    int number = 0;
    std::string started_from, kind, message;
    double strain_reached = 0.0;
  };

  void warn(const std::string& message) {
    if (!options_.warn) return;
    const std::lock_guard lock(warn_mutex_);
    options_.warn(message);
  }

  void worker(std::size_t slot) {
    for (;;) {
      const std::size_t k = next_.fetch_add(1);
      if (k >= order_.size()) return;
      process(order_[k], slot);
    }
  }

  // One run: skip, resume or start it; one retry; the failure record after the second failure.
  void process(std::size_t index, std::size_t slot) {
    const RunSpec& spec = design_.runs[index];
    {
      const std::lock_guard g(state_);
      if (!status_.runs[index].known_from.empty()) {  // done in a known dataset: nothing to run
        ++result_.skipped;
        return;
      }
    }
    const RunPaths p = paths_of(runs_dir_, spec.name);
    const RunLock lock(p.lock);
    if (!lock.held()) {
      if (!lock.error().empty()) warn("run " + spec.name + ": " + lock.error() + "; skipped");
      const std::lock_guard g(state_);
      ++result_.busy;
      return;
    }
    if (!lock.unsupported().empty() && !warned_unlocked_.exchange(true)) warn(lock.unsupported());
    std::error_code ec;
    // Finished (by this or an earlier session, or by another process while we waited)?
    if (fs::exists(p.record, ec)) {
      bool readable = false;
      std::string why;
      {
        const std::lock_guard hdf5(hdf5_);
        try {
          (void)detail::read_record_info(p.record.string());
          readable = true;
        } catch (const std::exception& e) {
          why = e.what();
        }
      }
      if (readable) {
        fs::remove(p.checkpoint, ec);  // left behind if a session died between the record and the clean-up
        const RunStatus now = read_status_serialised(p);
        const std::lock_guard g(state_);
        ++result_.skipped;
        if (status_.runs[index].state != RunState::done) ++done_now_;  // finished meanwhile by another process
        status_.runs[index] = now;
        return;
      }
      const fs::path aside = p.record.string() + ".corrupt";
      fs::rename(p.record, aside, ec);
      warn("run " + spec.name + ": its record is unreadable (" + why + "); moved to " + aside.string() +
           ", running it again");
    }
    if (fs::exists(p.failed, ec)) {
      if (!options_.retry_failed) {
        const std::lock_guard g(state_);
        ++result_.skipped;
        return;
      }
      fs::remove(p.failed, ec);
    }
    remove_temporaries(spec.name);

    std::vector<Attempt> attempts;
    for (int n = 1; n <= 2; ++n) {
      Attempt a;
      a.number = n;
      try {
        attempt(spec, p, slot, a);
        const RunStatus now = read_status_serialised(p);
        const std::lock_guard g(state_);
        ++result_.ran;
        ++done_now_;
        release(slot);
        status_.runs[index] = now;
        attempts.clear();
        break;
      } catch (const EmittedOnly&) {
        const std::lock_guard g(state_);
        ++result_.emitted;
        emitted_.push_back(spec.name);
        release(slot);
        attempts.clear();
        break;
      } catch (const std::exception& e) {
        a.kind = kind_of(e);
        a.message = e.what();
      } catch (...) {
        a.kind = "error";
        a.message = "unknown exception";
      }
      {
        const std::lock_guard g(state_);
        a.strain_reached = slots_[slot].strain;
      }
      attempts.push_back(a);
      // A fluidised bed is the physics of that point: a second attempt would only repeat it.
      if (a.kind == "fluidised") break;
      if (n == 1)
        warn("run " + spec.name + ": attempt 1 failed (" + a.kind + ": " + a.message + "); retrying once");
    }
    if (!attempts.empty()) {
      write_failure(spec, p, attempts);
      fs::remove(p.checkpoint, ec);
      warn("run " + spec.name + ": " + (attempts.size() == 1 ? "failed" : "failed twice") + " (" +
           attempts.back().kind + ": " + attempts.back().message + "); see " + p.failed.string());
      const std::lock_guard g(state_);
      release(slot);
      ++result_.failed_now;
      ++failed_now_;
      status_.runs[index].state = RunState::failed;
      status_.runs[index].diagnosis = attempts.back().message;
      status_.runs[index].has_checkpoint = false;
    }
    write_json();
  }

  // Starts (or resumes) the run and takes it to its record, with the sweep's engine.
  void attempt(const RunSpec& spec, const RunPaths& p, std::size_t slot, Attempt& a) {
    if (options_.engine == "lammps") attempt_lammps(spec, p, slot, a);
    else attempt_embedded(spec, p, slot, a);
  }

  // The LAMMPS engine: the cell prepared here (or the prepared state its checkpoint keeps), sheared by LAMMPS
  // in RUNS/NAME.lammps/, its series taken back into the record. A finished LAMMPS run already in that folder
  // (a deck emitted earlier and run by a batch job) is collected, not run again; an unfinished one starts
  // over (LAMMPS keeps no checkpoint of ours).
  // (run_sweep has checked that the decks reproduce every run's contact law.)
  void attempt_lammps(const RunSpec& spec, const RunPaths& p, std::size_t slot, Attempt& a) {
    auto cell = prepared_cell(spec, p, a);
    occupy(slot, spec, 0.0);
    cell->start_shear();
    const dem::LammpsEngineOptions lo{options_.lammps_command, p.lammps.string()};
    std::error_code ec;
    const bool collected = fs::exists(p.lammps / "in.shear", ec) && dem::lammps_run_finished(lo.work_dir);
    a.started_from = collected ? "a finished LAMMPS run in " + p.lammps.string() : "the prepared cell, through LAMMPS";
    if (!options_.emit_jobs_dir.empty() && !collected) {
      dem::write_lammps_run(*cell, lo);
      throw EmittedOnly("deck written");
    }
    const auto shear = collected ? dem::collect_lammps_shear(*cell, lo.work_dir) : dem::run_lammps_shear(*cell, lo);
    cell->adopt_peer_shear(shear.samples, shear.steps, shear.wall_s,
                           shear.version.empty() ? std::string("LAMMPS") : shear.version);
    const auto summary = cell->summarise();
    {
      const std::lock_guard hdf5(hdf5_);
      dem::write_run_record(p.record.string(), *cell, summary);
    }
    fs::remove(p.checkpoint, ec);
  }

  // The run's prepared cell: from its checkpoint when that holds the prepared state (no shear yet), else
  // prepared now and checkpointed (an embedded checkpoint part-way through the shear is not a LAMMPS start).
  std::unique_ptr<dem::ShearCell> prepared_cell(const RunSpec& spec, const RunPaths& p, Attempt& a) {
    std::error_code ec;
    if (fs::exists(p.checkpoint, ec)) {
      try {
        auto cell = dem::ShearCell::resume(p.checkpoint.string(), spec.config);
        if (cell->samples().empty() && cell->shear_steps() == 0) {
          a.started_from = "the prepared cell's checkpoint";
          return cell;
        }
      } catch (const std::exception& e) {
        warn("run " + spec.name + ": its checkpoint cannot be resumed (" + e.what() + "); preparing it again");
      }
    }
    return freshly_prepared(spec, p);
  }

  // A new cell, prepared on one thread and checkpointed (the preparation is not lost either).
  static std::unique_ptr<dem::ShearCell> freshly_prepared(const RunSpec& spec, const RunPaths& p) {
    auto cell = std::make_unique<dem::ShearCell>(spec.config);
    cell->simulation().set_threads(1);
    cell->prepare();
    cell->save_checkpoint(p.checkpoint.string());
    return cell;
  }

  // The worker slot now runs `spec`, from strain `start`.
  void occupy(std::size_t slot, const RunSpec& spec, double start) {
    const std::lock_guard g(state_);
    auto& s = slots_[slot];
    s.active = true;
    s.name = spec.name;
    s.strain = s.strain_start = start;
    s.strain_total = spec.config.strain;
    s.weight = weight(spec.config);
  }

  // The embedded engine, from the run's checkpoint when there is one.
  void attempt_embedded(const RunSpec& spec, const RunPaths& p, std::size_t slot, Attempt& a) {
    std::unique_ptr<dem::ShearCell> cell;
    std::error_code ec;
    if (fs::exists(p.checkpoint, ec)) {
      try {
        cell = dem::ShearCell::resume(p.checkpoint.string(), spec.config);
      } catch (const std::exception& e) {
        const fs::path aside = p.checkpoint.string() + ".corrupt";
        fs::rename(p.checkpoint, aside, ec);
        warn("run " + spec.name + ": its checkpoint cannot be resumed (" + e.what() + "); moved to " +
             aside.string() + ", starting from scratch");
      }
    }
    const double start = cell && !cell->samples().empty() ? cell->samples().back().strain : 0.0;
    a.started_from = cell ? "checkpoint at strain " + rheology::format_short(start) : "scratch";
    if (cell) {
      const std::lock_guard g(state_);
      ++result_.resumed;
    }
    occupy(slot, spec, start);
    if (!cell) cell = freshly_prepared(spec, p);
    cell->simulation().set_threads(1);
    dem::ShearRunOptions run_options;
    run_options.checkpoint_path = p.checkpoint.string();
    run_options.checkpoint_every_strain = design_.settings.checkpoint_every;
    run_options.progress = [this, slot](double strain, double, double) {
      const std::lock_guard g(state_);
      slots_[slot].strain = strain;
    };
    cell->run(run_options);
    const auto summary = cell->summarise();
    {
      const std::lock_guard hdf5(hdf5_);
      dem::write_run_record(p.record.string(), *cell, summary);
    }
    fs::remove(p.checkpoint, ec);
  }

  void write_failure(const RunSpec& spec, const RunPaths& p, const std::vector<Attempt>& attempts) {
    ordered_json j;
    j["run"] = spec.name;
    j["groups"] = describe(spec);
    j["labels"] = spec.labels;
    j["diagnosis"] = attempts.back().message;
    j["kind"] = attempts.back().kind;
    ordered_json list = ordered_json::array();
    for (const auto& a : attempts)
      list.push_back({{"attempt", a.number},
                      {"started_from", a.started_from},
                      {"kind", a.kind},
                      {"message", a.message},
                      {"strain_reached", a.strain_reached}});
    j["attempts"] = list;
    j["config"] = config_json(spec.config);
    j["code_version"] = dem::code_version();
    j["next"] = "the sweep skips this run from now on; delete this file, or run the sweep with --retry-failed, to "
                "run it again";
    rheology::write_file_atomically(p.failed.string(), j.dump(2) + "\n");
  }

  // Temporary files of this run that a killed session left (ours are named PATH.tmp.PID).
  void remove_temporaries(const std::string& name) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(runs_dir_, ec)) {
      const std::string f = entry.path().filename().string();
      for (const std::string& prefix : {name + ".h5.tmp.", name + ".checkpoint.tmp.", name + ".failed.json.tmp."})
        if (f.rfind(prefix, 0) == 0) fs::remove(entry.path(), ec);
    }
  }

  RunStatus read_status_serialised(const RunPaths& p) {
    const std::lock_guard hdf5(hdf5_);
    return read_status(p);
  }

  void release(std::size_t slot) {  // state_ held
    auto& s = slots_[slot];
    work_done_ += s.weight * (s.strain_total - s.strain_start) / std::max(s.strain_total, 1e-300);
    s = Slot{};
  }

  void write_json() {
    SweepStatus copy;
    {
      const std::lock_guard g(state_);
      copy = status_;
    }
    count(copy);
    const std::lock_guard j(json_mutex_);
    try {
      write_sweep_json(design_, copy, options_.out_dir);
    } catch (const std::exception& e) {
      warn(std::string("cannot write sweep.json: ") + e.what());
    }
  }

  SweepProgress snapshot() {
    const std::lock_guard g(state_);
    SweepProgress pr;
    pr.total = mine_.size();
    pr.done = done_before_ + done_now_;
    pr.failed = failed_before_ + failed_now_;
    pr.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    double done = work_done_;
    for (const auto& s : slots_) {
      if (!s.active) continue;
      pr.running.push_back({s.name, s.strain, s.strain_total});
      done += s.weight * (s.strain - s.strain_start) / std::max(s.strain_total, 1e-300);
    }
    if (done > 0.0 && work_total_ > 0.0) pr.eta_s = pr.elapsed_s * std::max(0.0, work_total_ - done) / done;
    return pr;
  }

  void monitor_loop() {
    std::unique_lock lock(state_);
    while (!finished_) {
      wake_.wait_for(lock, std::chrono::duration<double>(options_.progress_interval_s));
      if (finished_) break;
      lock.unlock();
      options_.progress(snapshot());
      lock.lock();
    }
  }

  const SweepDesign& design_;
  const SweepOptions& options_;
  fs::path runs_dir_;
  std::vector<std::size_t> mine_, order_;
  std::atomic<std::size_t> next_{0};
  std::atomic<bool> warned_unlocked_{false};
  std::mutex hdf5_;        // the Open MPI build of HDF5 is not thread-safe
  std::mutex state_;       // status_, slots_, counters
  std::mutex json_mutex_;  // one writer of sweep.json at a time
  std::mutex warn_mutex_;
  std::condition_variable wake_;
  bool finished_ = false;
  SweepStatus status_;
  std::vector<Slot> slots_;
  SweepResult result_;
  std::vector<std::string> emitted_;  ///< runs whose LAMMPS deck --emit-jobs wrote (state_ held)
  std::size_t done_before_ = 0, failed_before_ = 0, done_now_ = 0, failed_now_ = 0;
  double work_total_ = 0.0, work_done_ = 0.0;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace

SweepResult run_sweep(const SweepDesign& design, const SweepOptions& options) {
  if (options.out_dir.empty()) throw rheology::InputError("out", "missing; allowed: a directory for the sweep");
  if (options.workers < 0 || options.workers > 4096)
    throw rheology::InputError("workers", "got " + std::to_string(options.workers) +
                                              "; allowed: an integer in [1, 4096] (0: the CPUs of this process)");
  if (options.share.size < 1 || options.share.rank < 0 || options.share.rank >= options.share.size)
    throw rheology::InputError("rank", "got rank " + std::to_string(options.share.rank) + " of " +
                                           std::to_string(options.share.size) + "; allowed: 0 <= rank < size");
  if (options.runs)
    for (const auto i : *options.runs)
      if (i >= design.runs.size())
        throw rheology::InputError("runs", "got run index " + std::to_string(i) + "; allowed: below the design's " +
                                               std::to_string(design.runs.size()) + " runs");
  if (options.engine != "vibrheo" && options.engine != "lammps")
    throw rheology::InputError("engine", "got \"" + options.engine + "\"; allowed: \"vibrheo\" or \"lammps\"");
  if (!options.emit_jobs_dir.empty() && options.engine != "lammps")
    throw rheology::InputError("emit-jobs", "needs engine \"lammps\" (it writes LAMMPS decks)");
  if (options.engine == "lammps" && options.lammps_command.find_first_not_of(" \t") == std::string::npos)
    throw rheology::InputError("lmp", "empty; allowed: the LAMMPS executable or launcher line (\"lmp\", \"mpirun -np 4 lmp\")");
  // Every run LAMMPS is to shear must have a contact law its decks reproduce: refused here, before any work.
  if (options.engine == "lammps")
    for (const auto& run : design.runs) {
      try {
        dem::check_lammps_exportable(run.config);
      } catch (const std::invalid_argument& e) {
        throw rheology::InputError("engine", "run " + run.name + ": " + e.what());
      }
    }
  Runner runner(design, options);
  return runner.run();
}

}  // namespace vibrheo::calibration
