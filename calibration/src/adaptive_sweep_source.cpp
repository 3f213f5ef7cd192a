// SweepFolderSource: adaptive sampling's runs from a sweep folder (run by the sweep runner, or replayed from
// another folder's records), with the folder's lock that keeps a second adaptive sweep out.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "vibrheo/calibration/adaptive.hpp"
#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::calibration {

namespace fs = std::filesystem;
using rheology::InputError;

SweepFolderSource::SweepFolderSource(const SweepDesign& design, SweepOptions options, std::string replay_from)
    : design_(design),
      options_(std::move(options)),
      replay_from_(std::move(replay_from)),
      known_(design.settings.known),
      rows_(design.runs.size()) {
  if (options_.out_dir.empty()) throw InputError("out", "missing; allowed: a folder for the sweep");
  const fs::path out(options_.out_dir);
  std::error_code ec;
  if (!replay_from_.empty()) {
    if (!fs::is_directory(fs::path(replay_from_) / "runs", ec))
      throw InputError("replay", "got '" + replay_from_ + "': no runs/ folder there; allowed: a sweep folder");
    if (fs::equivalent(fs::path(replay_from_), out, ec))
      throw InputError("replay", "got '" + replay_from_ + "', the --out folder itself; allowed: another sweep folder");
  }
  fs::create_directories(out / "runs");
  const fs::path lock = out / "adaptive.lock";
  lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) throw std::runtime_error("cannot open " + lock.string() + ": " + std::strerror(errno));
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    if (err == EWOULDBLOCK) {
      ::close(lock_fd_);
      lock_fd_ = -1;
      throw InputError("out", "another adaptive sweep is running in " + out.string() + " (it holds " + lock.string() +
                                  "); allowed: one adaptive sweep per folder");
    }
    if (options_.warn)
      options_.warn("file locks do not work in " + out.string() + " (" + std::strerror(err) +
                    "): two adaptive sweeps started at once on this folder would both choose runs");
  }
}

SweepFolderSource::~SweepFolderSource() {
  if (lock_fd_ < 0) return;
  std::error_code ec;
  fs::remove(fs::path(options_.out_dir) / "adaptive.lock", ec);
  ::close(lock_fd_);
}

std::vector<RunOutcome> SweepFolderSource::outcomes() {
  const auto st = scan_status(design_, options_.out_dir);
  const fs::path runs = fs::path(options_.out_dir) / "runs";
  std::vector<RunOutcome> out(design_.runs.size());
  for (std::size_t i = 0; i < design_.runs.size(); ++i) {
    out[i].state = st.runs[i].state;
    if (out[i].state == RunState::failed && options_.retry_failed) out[i].state = RunState::pending;
    if (out[i].state != RunState::done) continue;
    if (!rows_[i] && !st.runs[i].known_from.empty()) {
      if (const auto m = known_.find(design_.runs[i]); m.row) rows_[i] = *m.row;
    }
    if (!rows_[i]) {
      try {
        rows_[i] = read_run_row((runs / (design_.runs[i].name + ".h5")).string());
      } catch (const std::exception&) {
        out[i].state = RunState::pending;  // renamed away or corrupt since the scan: the runner deals with it
        continue;
      }
    }
    out[i].row = rows_[i];
  }
  return out;
}

void SweepFolderSource::run(const std::vector<std::size_t>& runs) {
  if (replay_from_.empty()) {
    SweepOptions o = options_;
    o.runs = runs;
    const auto r = run_sweep(design_, o);
    ran_ += r.ran;
    failed_now_ += r.failed_now;
    busy_ += r.busy;
    return;
  }
  const fs::path from = fs::path(replay_from_) / "runs", to = fs::path(options_.out_dir) / "runs";
  auto copy = [](const fs::path& src, const fs::path& dst) {
    std::ifstream in(src, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read " + src.string());
    std::ostringstream bytes;
    bytes << in.rdbuf();
    rheology::write_file_atomically(dst.string(), bytes.str());
  };
  std::error_code ec;
  for (auto i : runs) {
    const auto& name = design_.runs[i].name;
    if (fs::exists(to / (name + ".h5"), ec) || fs::exists(to / (name + ".failed.json"), ec)) continue;
    if (fs::exists(from / (name + ".h5"), ec)) {
      copy(from / (name + ".h5"), to / (name + ".h5"));
      ++ran_;
    } else if (fs::exists(from / (name + ".failed.json"), ec)) {
      copy(from / (name + ".failed.json"), to / (name + ".failed.json"));
      ++ran_;
      ++failed_now_;
    } else {
      throw InputError("replay", replay_from_ + " has no record of run " + name + " (" + describe(design_.runs[i]) +
                                     "), which adaptive sampling chose; allowed: a sweep folder holding every "
                                     "run the adaptive sweep chooses (run the DEM without --replay)");
    }
  }
  write_sweep_json(design_, scan_status(design_, options_.out_dir), options_.out_dir);
}

}  // namespace vibrheo::calibration
