// Known runs: a sweep takes the runs of a committed dataset as done (a fresh clone reruns none of them), a row
// whose inputs or results version differ is not taken, and `dataset build` merges what is known with what was run
// into a dataset that hashes as the one it came from.

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "vibrheo/calibration/dataset.hpp"
#include "vibrheo/calibration/known_runs.hpp"
#include "vibrheo/calibration/sweep_design.hpp"
#include "vibrheo/calibration/sweep_runner.hpp"
#include "vibrheo/dem/run_record.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "test_support.hpp"

namespace cal = vibrheo::calibration;
namespace fs = std::filesystem;

namespace {

// Tiny cells (100 grains, I = 1e-2, t_c/25, strain 0.2): a fraction of a second each.
std::string tiny_sweep(const std::string& sweep_extra, const std::string& design) {
  return "[sweep]\nname = \"tiny\"\n" + sweep_extra +
         "\n[cell]\nn_particles = 100\nL = 4\nI = 1e-2\nsteps_per_collision = 25\nstrain = 0.2\n\n" + design;
}

const char* three_runs = R"(
[[grid]]
label = "scan"
A2_over_p = 10
Gamma = [10, 100]

[[list]]
label = "plain"
I = 2e-2
)";

const char* four_runs = R"(
[[grid]]
label = "scan"
A2_over_p = 10
Gamma = [10, 100]

[[list]]
label = "plain"
I = [2e-2, 3e-2]
)";

cal::SweepOptions options(const std::string& out) {
  cal::SweepOptions o;
  o.out_dir = out;
  o.workers = 2;
  return o;
}

// The three runs, run for real once, into a dataset.
struct KnownFixture {
  vibrheo::test::TempDir tmp{"vibrheo-known-test"};
  std::string dataset;
  KnownFixture() {
    const auto design = cal::parse_sweep(tiny_sweep("", three_runs), "first.toml");
    const auto r = cal::run_sweep(design, options(tmp.file("first")));
    REQUIRE(r.ran == 3);
    dataset = tmp.file("known.h5");
    cal::build_dataset(tmp.file("first"), dataset);
  }
  // A sweep file next to the dataset that names it, relative to the file's folder.
  cal::SweepDesign sweep_naming(const std::string& known, const char* design) const {
    const auto file = tmp.write("sweep-" + std::to_string(std::hash<std::string>{}(known + design)) + ".toml",
                                tiny_sweep("known = \"" + known + "\"\n", design));
    return cal::read_sweep_file(file.string());
  }
};

}  // namespace

TEST_CASE("a sweep takes a known dataset's runs as done: a fresh folder reruns none, and dataset build merges",
          "[calibration][known]") {
  KnownFixture f;
  const auto design = f.sweep_naming("known.h5", four_runs);
  REQUIRE(design.settings.known.size() == 1);
  CHECK(fs::equivalent(design.settings.known[0], f.dataset));

  // The dry run's view, with no folder at all: three done from the dataset, one pending.
  const auto before = cal::scan_status(design, "");
  CHECK(before.done == 3);
  CHECK(before.known == 3);
  CHECK(before.pending == 1);

  // A real resume in a fresh folder runs only the new run.
  const auto out = f.tmp.file("fresh");
  const auto r = cal::run_sweep(design, options(out));
  CHECK(r.ran == 1);
  CHECK(r.skipped == 3);
  CHECK(r.status.done == 4);
  CHECK(r.status.known == 3);
  std::size_t records = 0;
  for (const auto& e : fs::directory_iterator(fs::path(out) / "runs")) records += e.path().extension() == ".h5";
  CHECK(records == 1);

  // dataset build: the run's record and the three known rows, each naming where it came from.
  const auto merged_path = f.tmp.file("merged.h5");
  const auto report = cal::build_dataset(out, merged_path);
  CHECK(report.rows == 4);
  CHECK(report.known == 3);
  const auto merged = cal::read_dataset(merged_path);
  const auto known = cal::read_dataset(f.dataset);
  std::map<std::string, const cal::DatasetRow*> known_by_name;
  for (const auto& row : known.rows) known_by_name[row.name] = &row;
  std::size_t from_known = 0;
  for (const auto& row : merged.rows) {
    INFO(row.name << ": " << row.origin);
    if (known_by_name.count(row.name)) {
      ++from_known;
      CHECK(row.origin.rfind("known " + design.settings.known[0] + " (record ", 0) == 0);
      CHECK(row.mu == known_by_name[row.name]->mu);
      CHECK(row.series_mu == known_by_name[row.name]->series_mu);
    } else {
      CHECK(row.origin.rfind("record ", 0) == 0);
    }
    // Every row carries its granular temperature profile.
    CHECK(row.has_profile);
    CHECK(row.T_bulk > 0.0);
    CHECK(row.profile_T.size() == row.profile_z.size());
  }
  CHECK(from_known == 3);

  // The same design without the new run, from the dataset alone: the same content, the same hash.
  const auto same = f.sweep_naming("known.h5", three_runs);
  const auto out2 = f.tmp.file("only-known");
  CHECK(cal::run_sweep(same, options(out2)).ran == 0);
  const auto rebuilt_path = f.tmp.file("rebuilt.h5");
  cal::DatasetOptions with_design;
  with_design.design = &same;
  CHECK(cal::build_dataset(out2, rebuilt_path, with_design).known == 3);
  const auto rebuilt = cal::read_dataset(rebuilt_path);
  CHECK(cal::dataset_hash(rebuilt) == cal::dataset_hash(known));
  CHECK(cal::dataset_hash(merged) != cal::dataset_hash(known));
  // Rebuilt from itself, a row keeps its first origin (no nesting).
  CHECK(rebuilt.rows[0].origin == merged.rows[0].origin);
}

TEST_CASE("a known row whose inputs or results version differ from the run is not taken as done",
          "[calibration][known]") {
  KnownFixture f;
  auto edited = cal::read_dataset(f.dataset);
  REQUIRE(edited.rows.size() == 3);
  edited.rows[0].p_tilde *= 1.01;                                   // same name, other inputs
  edited.rows[1].results_version = vibrheo::dem::results_version() + 1;  // measured by another engine
  cal::write_dataset(f.tmp.file("edited.h5"), edited);
  const auto design = f.sweep_naming("edited.h5", three_runs);
  const auto st = cal::scan_status(design, "");
  CHECK(st.done == 1);
  CHECK(st.pending == 2);
  std::map<std::string, const cal::RunStatus*> by_name;
  for (std::size_t i = 0; i < design.runs.size(); ++i) by_name[design.runs[i].name] = &st.runs[i];
  REQUIRE(by_name.count(edited.rows[0].name));
  CHECK_THAT(by_name[edited.rows[0].name]->known_mismatch, Catch::Contains("p_tilde"));
  CHECK(by_name[edited.rows[0].name]->state == cal::RunState::pending);
  CHECK_THAT(by_name[edited.rows[1].name]->known_mismatch, Catch::Contains("results version"));
  CHECK(by_name[edited.rows[2].name]->state == cal::RunState::done);
  // A run's own record in the folder wins over a known row (and over a mismatch).
  const auto out = f.tmp.file("resume");
  const auto r = cal::run_sweep(design, options(out));
  CHECK(r.ran == 2);
  CHECK(r.skipped == 1);
  CHECK(r.status.known == 1);
  CHECK(r.status.done == 3);
}

TEST_CASE("a known row with a temperature profile supersedes one without, and --rerun-without-profiles reruns the rest",
          "[calibration][known]") {
  KnownFixture f;
  // The same three rows twice: first without their profiles (as rows measured before profiles were recorded),
  // then, in a second dataset, two of them with their profiles (measured again).
  auto old_rows = cal::read_dataset(f.dataset);
  REQUIRE(old_rows.rows.size() == 3);
  auto again = old_rows;
  for (auto& row : old_rows.rows) {
    row.has_profile = false;
    row.T_bulk = row.T_inst_bulk = 0.0;
    row.profile_z = row.profile_grains = row.profile_vx = row.profile_T = row.profile_T_inst = row.profile_phi = {};
  }
  again.rows.pop_back();
  cal::write_dataset(f.tmp.file("old.h5"), old_rows);
  cal::write_dataset(f.tmp.file("again.h5"), again);
  const auto file = f.tmp.write("both.toml", tiny_sweep("known = [\"old.h5\", \"again.h5\"]\n", three_runs));
  auto design = cal::read_sweep_file(file.string());
  const cal::KnownRuns known(design.settings.known);
  std::size_t with_profile = 0;
  for (const auto& r : design.runs) {
    const auto m = known.find(r);
    REQUIRE(m.row != nullptr);  // every run is known ...
    with_profile += m.row->has_profile;
    CHECK(fs::path(m.dataset).filename() == (m.row->has_profile ? "again.h5" : "old.h5"));
  }
  CHECK(with_profile == 2);  // ... from the dataset with its profile where there is one
  // Asked for profiles, the run known only without one is pending, and says why.
  design.settings.rerun_without_profiles = true;
  const auto st = cal::scan_status(design, "");
  CHECK(st.done == 2);
  CHECK(st.pending == 1);
  std::size_t said = 0;
  for (const auto& s : st.runs) said += s.known_mismatch.find("no granular-temperature profile") != std::string::npos;
  CHECK(said == 1);
  const auto out = f.tmp.file("rerun");
  const auto r = cal::run_sweep(design, options(out));
  CHECK(r.ran == 1);
  CHECK(r.status.done == 3);
  // dataset build with the same file (no rerun setting) takes the rerun's record and the two profiled rows.
  cal::DatasetOptions with_design;
  const auto plain = cal::read_sweep_file(file.string());
  with_design.design = &plain;
  cal::build_dataset(out, f.tmp.file("rebuilt.h5"), with_design);
  const auto rebuilt = cal::read_dataset(f.tmp.file("rebuilt.h5"));
  REQUIRE(rebuilt.rows.size() == 3);
  for (const auto& row : rebuilt.rows) CHECK(row.has_profile);
  // A row that does not stand for its run (other inputs) in the first dataset does not hide a row that does in
  // a later one; a run whose every row mismatches is pending with the first row's reason.
  auto wrong = again;
  for (auto& row : wrong.rows) row.p_tilde *= 1.01;
  cal::write_dataset(f.tmp.file("wrong.h5"), wrong);
  const auto later = f.tmp.write("later.toml", tiny_sweep("known = [\"wrong.h5\", \"old.h5\"]\n", three_runs));
  const auto d2 = cal::read_sweep_file(later.string());
  const cal::KnownRuns k2(d2.settings.known);
  for (const auto& run : d2.runs) {
    const auto m = k2.find(run);
    REQUIRE(m.row != nullptr);
    CHECK(fs::path(m.dataset).filename() == "old.h5");
    CHECK(m.mismatch.empty());
  }
  const cal::KnownRuns only_wrong({f.tmp.file("wrong.h5")});
  std::size_t pending = 0, with_reason = 0;
  for (const auto& run : d2.runs) {
    const auto m = only_wrong.find(run);
    if (m.row) continue;
    ++pending;
    with_reason += m.mismatch.find("wrong.h5") != std::string::npos && m.mismatch.find("p_tilde") != std::string::npos;
  }
  CHECK(pending == 3);
  CHECK(with_reason == 2);  // the third run has no row in wrong.h5 at all, and no reason
}

TEST_CASE("a known dataset that is missing, a folder or not a dataset is refused by name", "[calibration][known]") {
  vibrheo::test::TempDir tmp("vibrheo-known-errors");
  auto refused = [&](const std::string& known, const std::string& text) {
    const auto file = tmp.write("s.toml", tiny_sweep("known = " + known + "\n", three_runs));
    try {
      const auto d = cal::read_sweep_file(file.string());
      (void)cal::scan_status(d, "");
      FAIL("accepted: " << known);
    } catch (const vibrheo::rheology::InputError& e) {
      CHECK(e.field() == "sweep.known");
      CHECK_THAT(std::string(e.what()), Catch::Contains(text));
    }
  };
  refused("\"missing.h5\"", "does not exist");
  fs::create_directories(tmp.path() / "folder.h5");
  refused("\"folder.h5\"", "is not a regular file");
  refused("3", "expected a string or a list of strings");
  tmp.write("junk.h5", "not hdf5");
  refused("[\"junk.h5\"]", "cannot read");
}

TEST_CASE("a format-1 dataset loads as results version 1 with origins from its source, and hashes as its rewrite",
          "[calibration][known][dataset]") {
  // Three rows of the reference dataset as format 1 wrote it (no origin, results version or profiles).
  const std::string fixture = std::string(VIBRHEO_TEST_DATA_DIR) + "/dataset-format-1.h5";
  // It is in HDF5's original format (no metadata checksums): refused unless trusted, and upgraded once.
  CHECK_THROWS_WITH(cal::read_dataset(fixture), Catch::Contains("superblock version 0") &&
                                                    Catch::Contains("vibrheo dataset upgrade"));
  const auto d = cal::read_dataset(fixture, vibrheo::dem::h5::LegacyFormat::trusted);
  REQUIRE(d.rows.size() == 3);
  for (const auto& row : d.rows) {
    INFO(row.name);
    CHECK(row.results_version == 1);
    CHECK(row.origin == "record /sweeps/reference/runs/" + row.record);
    CHECK_FALSE(row.has_profile);
    CHECK(row.T_bulk == 0.0);
    CHECK(row.series_mu.size() > 100);
    CHECK(row.mu > 0.0);
  }
  vibrheo::test::TempDir tmp("vibrheo-format-1");
  cal::write_dataset(tmp.file("v2.h5"), d);  // what `vibrheo dataset upgrade` does
  const auto again = cal::read_dataset(tmp.file("v2.h5"));
  CHECK(again.rows[1].origin == d.rows[1].origin);
  CHECK(cal::dataset_hash(again) == cal::dataset_hash(d));
}
