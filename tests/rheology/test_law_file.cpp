#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <unistd.h>

#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/law_file.hpp"
#include "test_support.hpp"

using namespace vibrheo::rheology;
namespace fs = std::filesystem;

namespace {

void require_same(const VibrationLawParameters& a, const VibrationLawParameters& b) {
  CHECK(a.label == b.label);
  CHECK(a.source == b.source);
  CHECK(a.mu_s0 == b.mu_s0);
  CHECK(a.Gamma_on == b.Gamma_on);
  CHECK(a.Gamma_full == b.Gamma_full);
  CHECK(a.f_tilde_full == b.f_tilde_full);
  CHECK(a.f_tilde_off == b.f_tilde_off);
  CHECK(a.p_tilde_ref == b.p_tilde_ref);
  CHECK(a.weakened_below == b.weakened_below);
  REQUIRE(a.anchors.size() == b.anchors.size());
  for (std::size_t i = 0; i < a.anchors.size(); ++i) {
    CHECK(a.anchors[i].e_n == b.anchors[i].e_n);
    CHECK(a.anchors[i].beta == b.anchors[i].beta);
    CHECK(a.anchors[i].A2_over_p_half == b.anchors[i].A2_over_p_half);
  }
  CHECK(a.rate.form == b.rate.form);
  CHECK(a.rate.b == b.rate.b);
  CHECK(a.rate.a == b.rate.a);
  CHECK(a.rate.mu_2 == b.rate.mu_2);
  CHECK(a.rate.I_0 == b.rate.I_0);
  for (auto r : {&ValidityEnvelope::Gamma, &ValidityEnvelope::f_tilde, &ValidityEnvelope::A_tilde,
                 &ValidityEnvelope::p_tilde, &ValidityEnvelope::e_n, &ValidityEnvelope::A2_over_p,
                 &ValidityEnvelope::I}) {
    CHECK((a.envelope.*r).lo == (b.envelope.*r).lo);
    CHECK((a.envelope.*r).hi == (b.envelope.*r).hi);
  }
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  REQUIRE(pos != std::string::npos);
  return text.replace(pos, from.size(), to);
}

std::string error_of(const std::string& text) {
  try {
    (void)parse_law_json(text, "law.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("law file round trip is exact", "[law_file]") {
  auto P = VibrationLawParameters::paper_figures();
  require_same(parse_law_json(to_law_json(P)), P);
  // Awkward values survive bit for bit, and the JFP form too.
  P.mu_s0 = 0.1 + 1e-17 * 3;
  P.anchors[1].beta = 1.0 / 3.0;
  P.anchors[0].A2_over_p_half = 123.456789012345678;
  P.rate = RatePart{"jfp", 0.0, 1.0, 0.5, 0.279};
  require_same(parse_law_json(to_law_json(P)), P);

  vibrheo::test::TempDir dir("vibrheo-law-test");
  const auto file = (dir.path() / "law.json").string();
  write_law_file(file, P);
  require_same(read_law_file(file), P);
  // No temporary file is left behind.
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir.path())) ++n;
  CHECK(n == 1);
}

TEST_CASE("bad law files are refused with the key or the line", "[law_file][errors]") {
  const std::string good = to_law_json(VibrationLawParameters::paper_figures());
  CHECK(error_of(good).empty());
  // Malformed JSON: line and column.
  const std::string broken = replaced(good, "\"mu_s0\": 0.12,", "\"mu_s0\": 0.12,,");
  CHECK_THAT(error_of(broken), Catch::Contains("not valid JSON at line 7"));
  CHECK_THAT(error_of(""), Catch::Contains("not valid JSON"));
  // Unknown key, missing key, wrong type, out of range: the key path.
  CHECK_THAT(error_of(replaced(good, "\"gates\": {", "\"gates\": {\n    \"Gamma_of\": 1,")),
             Catch::Contains("gates.Gamma_of: unknown key"));
  CHECK_THAT(error_of(replaced(good, "\"mu_s0\": 0.12,", "")), Catch::Contains("mu_s0: missing key"));
  CHECK_THAT(error_of(replaced(good, "\"mu_s0\": 0.12", "\"mu_s0\": \"0.12\"")),
             Catch::Contains("mu_s0: expected a number"));
  CHECK_THAT(error_of(replaced(good, "\"beta\": 0.92", "\"beta\": -0.92")),
             Catch::Contains("amplitude.by_en[1].beta: got -0.92; allowed: (0, 5]"));
  CHECK_THAT(error_of(replaced(good, "\"format\": \"vibrheo-law\"", "\"format\": \"other\"")),
             Catch::Contains("format"));
  CHECK_THAT(error_of(replaced(good, "\"version\": 2", "\"version\": 7")), Catch::Contains("version"));
  CHECK_THAT(error_of("[1, 2]"), Catch::Contains("expected a JSON object"));
  // Every message starts with the file's name.
  CHECK_THAT(error_of(replaced(good, "\"mu_s0\": 0.12,", "")), Catch::StartsWith("law.json: "));
  CHECK_THROWS_AS(read_law_file("/nonexistent/law.json"), InputError);
}

TEST_CASE("the default law is the committed reference calibration", "[law_file][default]") {
  // The text built into the library must be the file data/ holds now (a stale build would fail here), and it
  // must be a calibration: a record of its dataset with intervals, not the paper's figures.
  const auto builtin = default_law();
  const auto committed = read_law_file(std::string(VIBRHEO_SOURCE_DIR) + "/data/reference-law.json");
  require_same(builtin, committed);
  CHECK(builtin.label == "calibrated");
  REQUIRE(builtin.calibration.has_value());
  CHECK(builtin.calibration->dataset == "reference-dataset.h5");
  CHECK(builtin.calibration->n_runs > 0);
  CHECK_FALSE(builtin.calibration->parameters.empty());
  // The source names the dataset, not a temporary path of the machine that fitted it.
  CHECK(builtin.source.find("/tmp") == std::string::npos);
  CHECK(builtin.source.find(".reference-stage") == std::string::npos);
  CHECK_NOTHROW(VibrationLaw(builtin));

  require_same(load_law(""), builtin);
  require_same(load_law("builtin:calibrated"), builtin);
  require_same(load_law("builtin:paper-figures"), VibrationLawParameters::paper_figures());
  CHECK(names_builtin_law("builtin:paper-figures"));
  CHECK_FALSE(names_builtin_law("data/reference-law.json"));
  CHECK(law_origin("").find("data/reference-law.json") != std::string::npos);
  CHECK(law_origin("some/law.json") == "some/law.json");
  try {
    (void)load_law("builtin:paper");
    FAIL("an unknown built-in name was accepted");
  } catch (const InputError& e) {
    CHECK(e.field() == "law");
    CHECK(std::string(e.what()).find("builtin:paper-figures") != std::string::npos);
  }
}

TEST_CASE("a law file's cross-validation record round-trips, and a bad one is refused by key", "[law_file][cv]") {
  auto P = VibrationLawParameters::paper_figures();
  CalibrationRecord rec;
  rec.dataset = "d.h5";
  rec.dataset_hash = "rows-fnv1a64:0000000000000001";
  rec.n_runs = 10;
  rec.method = "test";
  CrossValidationRecord cv;
  cv.method = "leave one scan out";
  cv.folds = 7;
  cv.folds_failed = 1;
  cv.all = {"all", 9, 0.05, 0.12};
  cv.by_group = {{"e_n 0.2", 4, 0.04, 0.1}, {"p_tilde 0.001", 9, 0.05, 0.12}};
  rec.cross_validation = cv;
  P.calibration = rec;
  const auto text = to_law_json(P);
  const auto back = parse_law_json(text);
  REQUIRE(back.calibration);
  REQUIRE(back.calibration->cross_validation);
  const auto& b = *back.calibration->cross_validation;
  CHECK(b.folds == 7);
  CHECK(b.folds_failed == 1);
  CHECK(b.all.rms == 0.05);
  REQUIRE(b.by_group.size() == 2);
  CHECK(b.by_group[1].group == "p_tilde 0.001");
  CHECK(b.by_group[0].max == 0.1);
  CHECK(to_law_json(back) == text);
  // Without the record (older law files) a calibrated file still loads.
  P.calibration->cross_validation.reset();
  CHECK_FALSE(parse_law_json(to_law_json(P)).calibration->cross_validation);
  CHECK_THAT(error_of(replaced(text, "\"folds_failed\": 1", "\"folds_failed\": 8")),
             Catch::Contains("calibration.cross_validation.folds_failed"));
  CHECK_THAT(error_of(replaced(text, "\"max\": 0.1\n", "\"max\": 0.01\n")),
             Catch::Contains("calibration.cross_validation.by_group[0].max: expected a number >= rms"));
}

TEST_CASE("the atomic writer never puts a failed composition under the final name, and clears dead temporaries",
          "[atomic_write]") {
  vibrheo::test::TempDir dir("vibrheo-atomic-test");
  const auto file = (dir.path() / "out.csv").string();
  write_file_atomically(file, std::string("complete\n"));
  // A stream that failed while it was filled (here: its failbit, as an allocation failure sets badbit).
  std::ostringstream broken;
  broken << "half a li";
  broken.setstate(std::ios::badbit);
  CHECK_THROWS_WITH(write_file_atomically(file, broken), Catch::Contains("composing its content failed"));
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(text == "complete\n");
  // A temporary of a process that is gone is removed by the next write of that name; a live one is kept.
  const auto dead = (dir.path() / "out.csv.tmp.4194305").string();  // above Linux's largest pid
  const auto alive = (dir.path() / ("out.csv.tmp." + std::to_string(::getppid()))).string();
  std::ofstream(dead) << "left by a killed run";
  std::ofstream(alive) << "being written";
  std::ostringstream good;
  good << "again\n";
  write_file_atomically(file, good);
  CHECK_FALSE(fs::exists(dead));
  CHECK(fs::exists(alive));
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir.path())) ++n;
  CHECK(n == 2);
}
