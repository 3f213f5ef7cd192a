#include "vibrheo/dem/lammps_engine.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <cerrno>
#include <csignal>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "vibrheo/dem/lammps_export.hpp"

namespace vibrheo::dem {

namespace fs = std::filesystem;

std::vector<ShearSample> read_lammps_series(const std::string& path, double gamma_dot, double dt) {
  std::ifstream in(path);
  if (!in) throw LammpsError("LAMMPS wrote no series: cannot open " + path);
  std::vector<ShearSample> out;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#')
      continue;
    std::istringstream ss(line);
    std::vector<double> v;
    std::string token;
    while (ss >> token) {
      char* end = nullptr;
      const double x = std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end != '\0' || !std::isfinite(x))
        throw LammpsError(path + ":" + std::to_string(line_no) + ": '" + token +
                          "' is not a finite number (LAMMPS wrote garbage)");
      v.push_back(x);
    }
    if (v.size() != 4 && v.size() != 7)
      throw LammpsError(path + ":" + std::to_string(line_no) + ": " + std::to_string(v.size()) +
                        " columns; expected 4 or 7 (step F_tau F_normal H [F_tau_bottom kinetic_energy coordination])");
    ShearSample s;
    s.step = static_cast<std::int64_t>(std::llround(v[0]));
    s.time = static_cast<double>(s.step) * dt;
    s.strain = gamma_dot * s.time;
    s.F_tau = v[1];
    s.F_normal = v[2];
    s.H = v[3];
    if (v.size() == 7) {
      s.F_tau_bottom = v[4];
      s.kinetic_energy = v[5];
      s.coordination = v[6];
    }
    out.push_back(s);
  }
  return out;
}

std::string write_lammps_run(const ShearCell& cell, const LammpsEngineOptions& options) {
  if (options.work_dir.find('\'') != std::string::npos)
    throw std::invalid_argument("LAMMPS work folder: got '" + options.work_dir + "'; allowed: a path without '");
  fs::create_directories(options.work_dir);
  const fs::path dir = fs::absolute(options.work_dir);
  // The deck names its files relative to the folder LAMMPS runs in (a batch job may run it elsewhere).
  LammpsDeckOptions deck;
  deck.data_path_in_deck = "cell.data";
  write_lammps_cell(cell, (dir / "cell.data").string(), (dir / "in.shear").string(), "series.txt", deck);
  // exec: the shell becomes LAMMPS (or its launcher), so that a signal to the shell's process reaches it.
  return "cd '" + dir.string() + "' && exec " + options.command + " -in in.shear -log log.lammps -screen none";
}

namespace {

// The first line of LAMMPS's log that starts with `prefix`, or "".
std::string log_line(const fs::path& log, const std::string& prefix) {
  std::ifstream in(log);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(prefix, 0) == 0) return line;
  return "";
}

// What the shell's status says: "exit status N" or "killed by signal N".
// Runs `line` with /bin/sh -c and waits for it; returns its wait status (-1 when it could not start), as
// std::system does. Unlike std::system, the child is asked to die with the thread that started it
// (PR_SET_PDEATHSIG, kept across the shell's exec of LAMMPS): a sweep that is killed leaves no LAMMPS behind.
int run_shell_line(const std::string& line) {
  const pid_t parent = ::getpid();
  const pid_t child = ::fork();
  if (child < 0) return -1;
  if (child == 0) {  // only async-signal-safe calls until exec
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);  // the parent died before the request took hold
    ::execl("/bin/sh", "sh", "-c", line.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(child, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return status;
}

std::string describe_status(int status) {
  if (status == -1) return "could not start the shell";
  if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "killed by signal " + std::to_string(WTERMSIG(status));
  return "status " + std::to_string(status);
}

}  // namespace

bool lammps_run_finished(const std::string& work_dir) {
  const fs::path dir = fs::absolute(work_dir);
  return !log_line(dir / "log.lammps", "Total wall time:").empty() && log_line(dir / "log.lammps", "ERROR").empty();
}

LammpsShear collect_lammps_shear(const ShearCell& cell, const std::string& work_dir) {
  const fs::path dir = fs::absolute(work_dir);
  const fs::path log = dir / "log.lammps";
  LammpsShear out;
  out.version = log_line(log, "LAMMPS (");
  // "Total wall time: H:MM:SS" closes a finished run's log.
  const std::string total = log_line(log, "Total wall time:");
  if (total.empty()) throw LammpsError("LAMMPS did not finish: no \"Total wall time\" in " + log.string());
  int h = 0, m = 0, sec = 0;
  if (std::sscanf(total.c_str(), "Total wall time: %d:%d:%d", &h, &m, &sec) == 3) out.wall_s = 3600.0 * h + 60.0 * m + sec;
  const double gamma_dot = cell.velocity() / cell.H_prepared();
  out.samples = read_lammps_series((dir / "series.txt").string(), gamma_dot, cell.dt());
  // LAMMPS counts steps from the data file; the cell's samples count them from the start of the run.
  for (auto& s : out.samples) s.step += cell.simulation().steps();
  const std::int64_t steps = cell.shear_total_steps();
  const auto expected = static_cast<std::size_t>(steps / cell.sample_interval());
  if (out.samples.size() < expected)
    throw LammpsError("LAMMPS wrote " + std::to_string(out.samples.size()) + " samples of the " +
                      std::to_string(expected) + " its deck asks for; see " + log.string());
  out.steps = steps;
  return out;
}

LammpsShear run_lammps_shear(const ShearCell& cell, const LammpsEngineOptions& options) {
  const std::string command = write_lammps_run(cell, options);
  const fs::path dir = fs::absolute(options.work_dir);
  std::error_code ec;
  fs::remove(dir / "series.txt", ec);
  fs::remove(dir / "log.lammps", ec);
  // LAMMPS's own screen output and the shell's (a missing executable) go to lmp.out.
  const std::string line = command + " > lmp.out 2>&1";
  const auto t0 = std::chrono::steady_clock::now();
  const int status = run_shell_line(line);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string error = log_line(dir / "log.lammps", "ERROR");
  if (status != 0 || !error.empty()) {
    std::string why = error.empty() ? log_line(dir / "lmp.out", "ERROR") : error;
    if (why.empty()) {  // the last line of lmp.out (the shell's "command not found", say)
      std::ifstream in(dir / "lmp.out");
      for (std::string l; std::getline(in, l);)
        if (!l.empty()) why = l;
    }
    throw LammpsError("LAMMPS failed (" + describe_status(status) + ")" + (why.empty() ? "" : ": " + why) +
                      "; see " + (dir / "log.lammps").string());
  }
  auto out = collect_lammps_shear(cell, options.work_dir);
  out.wall_s = wall_s;  // what the run cost here, launcher included
  return out;
}

}  // namespace vibrheo::dem
