// Real sweeps of tiny cells: end to end to a dataset, kill -9 and resume, corrupt records, blow-ups and
// their retry, MPI shares and runs locked by another process.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "vibrheo/calibration/dataset.hpp"
#include "vibrheo/calibration/sweep_design.hpp"
#include "vibrheo/calibration/sweep_runner.hpp"
#include "vibrheo/dem/run_record.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "test_support.hpp"

namespace cal = vibrheo::calibration;
namespace fs = std::filesystem;

namespace {

// Tiny cells: 100 grains, I = 1e-2, t_c/25; a fraction of a second each.
std::string tiny(double strain, const std::string& design) {
  return "[sweep]\nname = \"tiny\"\ncheckpoint_every = 0.02\n\n[cell]\nn_particles = 100\nL = 4\nI = 1e-2\n"
         "steps_per_collision = 25\nstrain = " +
         std::to_string(strain) + "\n\n" + design;
}

struct Collected {
  std::vector<std::string> messages;
  cal::SweepOptions options(const std::string& out, int workers = 2) {
    cal::SweepOptions o;
    o.out_dir = out;
    o.workers = workers;
    o.warn = [this](const std::string& m) { messages.push_back(m); };
    return o;
  }
  bool any(const std::string& text) const {
    for (const auto& m : messages)
      if (m.find(text) != std::string::npos) return true;
    return false;
  }
};

std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

void truncate_to_half(const fs::path& file) { fs::resize_file(file, fs::file_size(file) / 2); }

}  // namespace

TEST_CASE("a tiny real sweep goes end to end to a dataset and a second run skips it", "[calibration][sweep]") {
  vibrheo::test::TempDir tmp("vibrheo-sweep-test");
  const auto design = cal::parse_sweep(tiny(0.2, R"(
[[grid]]
label = "scan"
A2_over_p = 10
Gamma = [10, 100]

[[list]]
label = "plain"
I = 2e-2
)"),
                                       "tiny.toml");
  REQUIRE(design.runs.size() == 3);
  Collected c;
  const auto out = tmp.file("sweep");
  const auto r = cal::run_sweep(design, c.options(out));
  INFO(c.messages.size());
  CHECK(r.ran == 3);
  CHECK(r.failed_now == 0);
  CHECK(r.share_complete);
  CHECK(r.status.done == 3);
  CHECK(r.status.pending == 0);
  CHECK(r.status.core_seconds > 0.0);
  CHECK(c.messages.empty());
  // Only the records remain: no checkpoint, lock or temporary file.
  std::vector<std::string> expected;
  for (const auto& run : design.runs) expected.push_back(run.name + ".h5");
  std::sort(expected.begin(), expected.end());
  CHECK(files_in(fs::path(out) / "runs") == expected);
  // sweep.json: the design and the status.
  std::ifstream in(fs::path(out) / "sweep.json");
  const auto j = nlohmann::json::parse(in);
  CHECK(j.at("status").at("done") == 3);
  CHECK(j.at("status").at("failed") == 0);
  CHECK(j.at("runs").size() == 3);
  CHECK(j.at("runs")[0].at("state") == "done");
  CHECK(j.at("design").at("sweep_file_text") == design.source_text);

  const auto dataset = tmp.file("dataset.h5");
  const auto report = cal::build_dataset(out, dataset);
  CHECK(report.rows == 3);
  CHECK(report.refused == 0);
  const auto d = cal::read_dataset(dataset);
  REQUIRE(d.rows.size() == 3);
  CHECK(d.code_version == vibrheo::dem::code_version());
  std::map<std::string, const cal::RunSpec*> by_name;
  for (const auto& run : design.runs) by_name[run.name] = &run;
  for (const auto& row : d.rows) {
    INFO(row.name);
    REQUIRE(by_name.count(row.name));
    const auto& spec = *by_name[row.name];
    const auto rec = vibrheo::dem::read_run_record((fs::path(out) / "runs" / row.record).string());
    CHECK(row.mu == rec.summary.mu);
    CHECK(row.mu_stderr == rec.summary.mu_stderr);
    CHECK(row.I == rec.summary.I);
    CHECK(row.steps == rec.steps);
    CHECK(row.mu > 0.0);
    CHECK(row.mu_stderr > 0.0);
    // Measured I = v/<H> with v set from the prepared H: close to the target without vibration (which dilates).
    if (spec.config.A_tilde == 0.0) CHECK(row.I == Approx(spec.config.I).epsilon(0.03));
    CHECK(row.I <= spec.config.I * 1.03);
    CHECK(row.I_target == spec.config.I);
    CHECK(row.A_tilde == spec.config.A_tilde);
    CHECK(row.Gamma == Approx(spec.Gamma).epsilon(1e-12));
    CHECK(row.f_tilde == Approx(spec.f_tilde).epsilon(1e-12));
    CHECK(row.A2_over_p == Approx(spec.A2_over_p).epsilon(1e-12));
    CHECK(row.vibration_input == (spec.config.A_tilde > 0 ? "Gamma" : "none"));
    CHECK(row.labels == spec.labels.front());
    CHECK(row.particle_steps == Approx(static_cast<double>(row.steps * row.particles_total)));
    CHECK(row.steps_per_collision == 25.0);
    REQUIRE(!row.series_mu.empty());
    CHECK(row.series_mu.size() <= 200);
    CHECK(row.series_strain.back() == Approx(0.2).epsilon(0.05));
  }
  // Again: nothing to do.
  const auto again = cal::run_sweep(design, c.options(out));
  CHECK(again.ran == 0);
  CHECK(again.skipped == 3);
  CHECK(again.status.done == 3);
}

TEST_CASE("a sweep killed (SIGKILL) mid-run and restarted yields the same dataset", "[calibration][sweep][resume]") {
  vibrheo::test::TempDir tmp("vibrheo-sweep-test");
  // Two equal runs (the first in the queue is design run 0), one worker: the kill lands inside run 0.
  const auto design = cal::parse_sweep(tiny(0.8, "[[grid]]\nseed = [1, 2]\n"), "kill.toml");
  REQUIRE(design.runs.size() == 2);
  Collected c;
  const auto straight = tmp.file("straight");
  REQUIRE(cal::run_sweep(design, c.options(straight, 1)).ran == 2);

  const auto killed = tmp.file("killed");
  const fs::path checkpoint = fs::path(killed) / "runs" / (design.runs[0].name + ".checkpoint");
  const fs::path record = fs::path(killed) / "runs" / (design.runs[0].name + ".h5");
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    cal::SweepOptions o;
    o.out_dir = killed;
    o.workers = 1;
    (void)cal::run_sweep(design, o);
    ::_exit(0);
  }
  // Wait for the checkpoint after preparation and two more (each a new file renamed over it), then kill.
  ino_t last = 0;
  int changes = -1;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (changes < 2 && std::chrono::steady_clock::now() < deadline) {
    struct stat st {};
    if (::stat(checkpoint.c_str(), &st) == 0 && st.st_ino != last) {
      last = st.st_ino;
      ++changes;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  REQUIRE(WIFSIGNALED(status));
  REQUIRE(changes >= 2);
  REQUIRE_FALSE(fs::exists(record));  // killed before run 0 finished
  REQUIRE(fs::exists(checkpoint));

  const auto resumed = cal::run_sweep(design, c.options(killed, 1));
  CHECK(resumed.resumed == 1);
  CHECK(resumed.ran == 2);
  CHECK(resumed.status.done == 2);
  CHECK_FALSE(fs::exists(checkpoint));

  cal::build_dataset(straight, tmp.file("straight.h5"));
  cal::build_dataset(killed, tmp.file("killed.h5"));
  const auto a = cal::read_dataset(tmp.file("straight.h5"));
  const auto b = cal::read_dataset(tmp.file("killed.h5"));
  REQUIRE(a.rows.size() == 2);
  REQUIRE(b.rows.size() == 2);
  for (std::size_t k = 0; k < 2; ++k) {
    INFO(a.rows[k].name);
    CHECK(a.rows[k].name == b.rows[k].name);
    CHECK(a.rows[k].steps == b.rows[k].steps);
    CHECK(a.rows[k].mu == Approx(b.rows[k].mu).epsilon(1e-13).margin(0));
    CHECK(a.rows[k].mu_stderr == Approx(b.rows[k].mu_stderr).epsilon(1e-13).margin(0));
    CHECK(a.rows[k].H_mean == Approx(b.rows[k].H_mean).epsilon(1e-13).margin(0));
    CHECK(a.rows[k].series_mu == b.rows[k].series_mu);
  }
  CHECK(a.rows[0].mu != a.rows[1].mu);  // two seeds: two different runs
}

TEST_CASE("a sweep killed (SIGKILL) at random moments, again and again, ends with the records of an uninterrupted one",
          "[calibration][sweep][resume][kill]") {
  vibrheo::test::TempDir tmp("vibrheo-sweep-kill");
  const auto design = cal::parse_sweep(tiny(0.6, "[[grid]]\nseed = [1, 2, 3]\n"), "kills.toml");
  REQUIRE(design.runs.size() == 3);
  Collected c;
  const auto straight = tmp.file("straight");
  REQUIRE(cal::run_sweep(design, c.options(straight, 1)).ran == 3);

  const auto killed = tmp.file("killed");
  std::mt19937 rng(7);  // the moments: seeded, so a failure repeats
  std::uniform_int_distribution<int> delay_ms(20, 700);
  int kills = 0;
  for (int k = 0; k < 6; ++k) {
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
      cal::SweepOptions o;
      o.out_dir = killed;
      o.workers = 2;
      (void)cal::run_sweep(design, o);
      ::_exit(0);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(rng)));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    if (WIFSIGNALED(status)) ++kills;
  }
  INFO(kills << " of 6 attempts were killed before the sweep ended");
  CHECK(kills >= 3);
  const auto resumed = cal::run_sweep(design, c.options(killed, 2));
  CHECK(resumed.status.done == 3);
  CHECK(resumed.failed_now == 0);
  // Nothing but the records is left: no checkpoint, lock or temporary file.
  std::vector<std::string> expected;
  for (const auto& run : design.runs) expected.push_back(run.name + ".h5");
  std::sort(expected.begin(), expected.end());
  CHECK(files_in(fs::path(killed) / "runs") == expected);

  cal::build_dataset(straight, tmp.file("straight.h5"));
  cal::build_dataset(killed, tmp.file("killed.h5"));
  const auto a = cal::read_dataset(tmp.file("straight.h5"));
  const auto b = cal::read_dataset(tmp.file("killed.h5"));
  REQUIRE(a.rows.size() == 3);
  REQUIRE(b.rows.size() == 3);
  for (std::size_t k = 0; k < 3; ++k) {
    INFO(a.rows[k].name);
    CHECK(a.rows[k].name == b.rows[k].name);
    CHECK(a.rows[k].steps == b.rows[k].steps);
    CHECK(a.rows[k].series_mu == b.rows[k].series_mu);
    CHECK(a.rows[k].mu == Approx(b.rows[k].mu).epsilon(1e-13).margin(0));
    CHECK(a.rows[k].profile_T == b.rows[k].profile_T);
  }
}

TEST_CASE("dataset build reports a corrupt record and skips it and refuses to write nothing",
          "[calibration][dataset]") {
  vibrheo::test::TempDir tmp("vibrheo-sweep-test");
  const auto design = cal::parse_sweep(tiny(0.1, "[[grid]]\nseed = [1, 2, 3]\n"), "corrupt.toml");
  Collected c;
  const auto out = tmp.file("sweep");
  REQUIRE(cal::run_sweep(design, c.options(out)).ran == 3);
  const fs::path bad = fs::path(out) / "runs" / (design.runs[1].name + ".h5");
  const double mu_before = vibrheo::dem::read_run_record(bad.string()).summary.mu;
  truncate_to_half(bad);

  std::vector<std::string> warnings;
  cal::DatasetOptions options;
  options.warn = [&](const std::string& m) { warnings.push_back(m); };
  const auto report = cal::build_dataset(out, tmp.file("d.h5"), options);
  CHECK(report.rows == 2);
  CHECK(report.refused == 1);
  REQUIRE(warnings.size() == 1);
  CHECK_THAT(warnings[0], Catch::Contains(bad.string()));
  const auto d = cal::read_dataset(tmp.file("d.h5"));
  REQUIRE(d.rows.size() == 2);
  for (const auto& row : d.rows) CHECK(row.name != design.runs[1].name);

  // The sweep sets the corrupt record aside and runs it again: the same mu.
  const auto again = cal::run_sweep(design, c.options(out));
  CHECK(again.ran == 1);
  CHECK(c.any("unreadable"));
  CHECK(fs::exists(bad.string() + ".corrupt"));
  CHECK(vibrheo::dem::read_run_record(bad.string()).summary.mu == mu_before);

  // Nothing readable: an error, and no file.
  for (const auto& run : design.runs) truncate_to_half(fs::path(out) / "runs" / (run.name + ".h5"));
  CHECK_THROWS_WITH(cal::build_dataset(out, tmp.file("none.h5"), options), Catch::Contains("no readable run record"));
  CHECK_FALSE(fs::exists(tmp.file("none.h5")));
  CHECK_THROWS(cal::read_dataset(bad.string() + ".corrupt"));  // a run record is not a dataset
}

TEST_CASE("a run that blows up is retried once then recorded as failed with its diagnosis while the others finish",
          "[calibration][sweep][failure]") {
  vibrheo::test::TempDir tmp("vibrheo-sweep-test");
  const auto design = cal::parse_sweep(tiny(0.1, R"(
[[list]]
label = "fine"

[[list]]
label = "soft"
p_tilde = 1e-2
cell = { max_overlap = 0.01 }   # soft grains overlap by ~p_tilde d: beyond the blow-up threshold
)"),
                                       "blowup.toml");
  REQUIRE(design.runs.size() == 2);
  Collected c;
  const auto out = tmp.file("sweep");
  const auto r = cal::run_sweep(design, c.options(out));
  CHECK(r.ran == 1);
  CHECK(r.failed_now == 1);
  CHECK_FALSE(r.share_complete);
  CHECK(r.status.done == 1);
  CHECK(r.status.failed == 1);
  CHECK(c.any("attempt 1 failed"));
  CHECK(c.any("failed twice"));
  const fs::path failed = fs::path(out) / "runs" / (design.runs[1].name + ".failed.json");
  REQUIRE(fs::exists(failed));
  CHECK_FALSE(fs::exists(fs::path(out) / "runs" / (design.runs[1].name + ".checkpoint")));
  CHECK_FALSE(fs::exists(fs::path(out) / "runs" / (design.runs[1].name + ".h5")));
  std::ifstream in(failed);
  const auto j = nlohmann::json::parse(in);
  CHECK(j.at("kind") == "blow-up");
  CHECK_THAT(j.at("diagnosis").get<std::string>(), Catch::Contains("overlap") && Catch::Contains("max-overlap"));
  REQUIRE(j.at("attempts").size() == 2);
  CHECK(j.at("attempts")[0].at("kind") == "blow-up");
  CHECK(j.at("attempts")[1].at("started_from").get<std::string>().size() > 0);
  CHECK(j.at("config").at("p_tilde") == 0.01);

  // Again: the failure stands (not retried) ...
  const auto again = cal::run_sweep(design, c.options(out));
  CHECK(again.failed_now == 0);
  CHECK(again.ran == 0);
  CHECK(again.status.failed == 1);
  // ... unless asked.
  auto retry = c.options(out);
  retry.retry_failed = true;
  CHECK(cal::run_sweep(design, retry).failed_now == 1);
}

TEST_CASE("a bed the vibration fluidises is recorded once as fluidised, not retried as a blow-up",
          "[calibration][sweep][failure]") {
  vibrheo::test::TempDir tmp("vibrheo-sweep-test");
  // A_tilde = 1, Gamma = 100 at p_tilde = 1e-3 (A2/p = 1e3): one throw of the base lifts the lid ~50 d,
  // far above the bed (~6 d); the lid leaves the packing within ~40 000 steps.
  const auto design = cal::parse_sweep(tiny(0.6, R"(
[[list]]
label = "thrown"
p_tilde = 1e-3
A_tilde = 1
Gamma = 100
)"),
                                       "fluidised.toml");
  REQUIRE(design.runs.size() == 1);
  Collected c;
  const auto out = tmp.file("sweep");
  const auto r = cal::run_sweep(design, c.options(out));
  CHECK(r.ran == 0);
  CHECK(r.failed_now == 1);
  CHECK_FALSE(c.any("attempt 1 failed"));
  CHECK_FALSE(c.any("failed twice"));
  const fs::path failed = fs::path(out) / "runs" / (design.runs[0].name + ".failed.json");
  REQUIRE(fs::exists(failed));
  std::ifstream in(failed);
  const auto j = nlohmann::json::parse(in);
  CHECK(j.at("kind") == "fluidised");
  CHECK_THAT(j.at("diagnosis").get<std::string>(),
             Catch::Contains("left the packing") && Catch::Contains("throws the lid"));
  CHECK(j.at("attempts").size() == 1);
}

TEST_CASE("MPI ranks take disjoint shares and a run locked by another process is left to it", "[calibration][mpi]") {
  std::map<std::string, std::string> env{{"OMPI_COMM_WORLD_SIZE", "4"}, {"OMPI_COMM_WORLD_RANK", "3"}};
  auto lookup = [&env](const char* name) -> const char* {
    const auto it = env.find(name);
    return it == env.end() ? nullptr : it->second.c_str();
  };
  auto share = cal::detect_mpi_share(lookup);
  CHECK(share.rank == 3);
  CHECK(share.size == 4);
  env = {{"PMI_SIZE", "2"}, {"PMI_RANK", "0"}};
  share = cal::detect_mpi_share(lookup);
  CHECK(share.rank == 0);
  CHECK(share.size == 2);
  env.clear();
  share = cal::detect_mpi_share(lookup);
  CHECK(share.size == 1);
  CHECK(share.source.empty());
  env = {{"PMI_SIZE", "2"}, {"PMI_RANK", "2"}};
  CHECK_THROWS_WITH(cal::detect_mpi_share(lookup), Catch::Contains("PMI_RANK"));
  env = {{"OMPI_COMM_WORLD_SIZE", "two"}, {"OMPI_COMM_WORLD_RANK", "0"}};
  CHECK_THROWS_WITH(cal::detect_mpi_share(lookup), Catch::Contains("OMPI_COMM_WORLD_SIZE"));
  CHECK(cal::available_cpus() >= 1);

  vibrheo::test::TempDir tmp("vibrheo-sweep-test");
  const auto design = cal::parse_sweep(tiny(0.1, "[[grid]]\nseed = [1, 2, 3, 4]\n"), "mpi.toml");
  Collected c;
  const auto out = tmp.file("sweep");
  auto rank0 = c.options(out);
  rank0.share = {0, 2, "test"};
  const auto r0 = cal::run_sweep(design, rank0);
  CHECK(r0.share_total == 2);
  CHECK(r0.ran == 2);
  CHECK(r0.share_complete);
  CHECK(r0.status.done == 2);
  CHECK(r0.status.runs[0].state == cal::RunState::done);
  CHECK(r0.status.runs[1].state == cal::RunState::pending);
  CHECK(r0.status.runs[2].state == cal::RunState::done);
  auto rank1 = c.options(out);
  rank1.share = {1, 2, "test"};
  const auto r1 = cal::run_sweep(design, rank1);
  CHECK(r1.ran == 2);
  CHECK(r1.status.done == 4);

  // A run whose lock another process holds is not touched.
  const auto out2 = tmp.file("locked");
  fs::create_directories(fs::path(out2) / "runs");
  const auto lock_path = fs::path(out2) / "runs" / (design.runs[2].name + ".lock");
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT, 0644);
  REQUIRE(fd >= 0);
  REQUIRE(::flock(fd, LOCK_EX) == 0);
  const pid_t holder = ::fork();  // the lock belongs to another process, as with a second sweep
  REQUIRE(holder >= 0);
  if (holder == 0) {
    ::pause();
    ::_exit(0);
  }
  ::close(fd);  // the child still holds it
  const auto r2 = cal::run_sweep(design, c.options(out2));
  CHECK(r2.busy == 1);
  CHECK(r2.ran == 3);
  CHECK_FALSE(r2.share_complete);
  CHECK(r2.status.runs[2].state == cal::RunState::pending);
  ::kill(holder, SIGKILL);
  ::waitpid(holder, nullptr, 0);
  const auto r3 = cal::run_sweep(design, c.options(out2));
  CHECK(r3.ran == 1);
  CHECK(r3.status.done == 4);
}

TEST_CASE("one worker runs the longest runs first by default and the sweep file's order on request",
          "[calibration][sweep]") {
  // The cheap run (I = 4e-2: a quarter of the steps) is listed first.
  const auto design = cal::parse_sweep(tiny(0.1, "[[list]]\nlabel = \"cheap\"\nI = 4e-2\n\n[[list]]\nlabel = \"long\"\nI = 1e-2\n"),
                                       "order.toml");
  REQUIRE(design.runs.size() == 2);
  const auto& cheap = design.runs[0].name;
  const auto& longer = design.runs[1].name;
  for (const bool design_order : {false, true}) {
    vibrheo::test::TempDir tmp("vibrheo-sweep-test");
    Collected c;
    auto options = c.options(tmp.file("sweep"), 1);
    options.design_order = design_order;
    REQUIRE(cal::run_sweep(design, options).ran == 2);
    const fs::path runs = fs::path(tmp.file("sweep")) / "runs";
    const auto t_cheap = fs::last_write_time(runs / (cheap + ".h5"));
    const auto t_long = fs::last_write_time(runs / (longer + ".h5"));
    INFO("design order " << design_order);
    CHECK((design_order ? t_cheap < t_long : t_long < t_cheap));
  }
}
