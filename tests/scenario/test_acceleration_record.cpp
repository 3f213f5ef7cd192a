// Reading, writing and integrating acceleration records: every accepted form is read in SI units, and every bad
// row is refused with the key, the file and the line named.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <string>

#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/scenario/acceleration_record.hpp"
#include "test_support.hpp"

using namespace vibrheo;

namespace {

// The test program's scratch folder, removed when the program ends.
std::string write_temp(const std::string& name, const std::string& content) {
  static const vibrheo::test::TempDir dir("vibrheo-scenario-tests");
  return dir.write(name, content).string();
}

// `n` rows t = k dt, a = sin(t) (lines 2 .. n+1 after the header on line 1).
std::string rows(std::size_t n, double dt = 0.01) {
  std::ostringstream s;
  s.precision(17);
  for (std::size_t k = 0; k < n; ++k) s << static_cast<double>(k) * dt << ',' << std::sin(static_cast<double>(k) * dt) << '\n';
  return s.str();
}

// The message of the InputError that reading `content` raises (fails the test if none is raised).
std::string refusal(const std::string& name, const std::string& content) {
  const auto path = write_temp(name, content);
  try {
    scenario::read_acceleration_record(path, "shaking.record");
  } catch (const rheology::InputError& e) {
    CHECK(e.field() == "shaking.record");
    return e.what();
  }
  FAIL("no InputError for " << name);
  return "";
}

}  // namespace

TEST_CASE("a record file with comments and each accepted header is read in SI units", "[scenario][record]") {
  const std::string body = rows(20);
  const auto si = scenario::read_acceleration_record(
      write_temp("si.csv", "# a comment\n\n  # another, indented\nt_s,a_m_s2\r\n" + body + "# trailing comment\n"), "r");
  REQUIRE(si.size() == 20);
  CHECK(si.t[3] == Approx(0.03));
  CHECK(si.a[3] == Approx(std::sin(0.03)));
  CHECK(si.time_step() == Approx(0.01));
  CHECK(si.duration() == Approx(0.19));
  const auto bare = scenario::read_acceleration_record(write_temp("bare.csv", " t , a \n" + body), "r");
  CHECK(bare.a[7] == si.a[7]);
  // In units of g: converted with standard gravity.
  const auto in_g = scenario::read_acceleration_record(write_temp("g.csv", "t_s,a_g\n" + body), "r");
  CHECK(in_g.a[7] == Approx(si.a[7] * scenario::standard_gravity));
  CHECK(scenario::peak_ground_acceleration(in_g) == Approx(std::sin(0.19) * 9.80665));
}

TEST_CASE("bad record rows are refused with the file and the line named", "[scenario][record]") {
  const std::string header = "t_s,a_m_s2\n";
  // Line numbers count every line of the file: the header is line 1, the data start on line 2.
  CHECK_THAT(refusal("order.csv", header + rows(10) + "0.05,1\n" + rows(10)),
             Catch::Contains("order.csv:12:") && Catch::Contains("not after the previous row"));
  CHECK_THAT(refusal("repeat.csv", "# comment\n" + header + "0,0\n0.01,0\n0.01,1\n" + rows(20)),
             Catch::Contains("repeat.csv:5:") && Catch::Contains("increase strictly"));
  CHECK_THAT(refusal("nan.csv", header + rows(5) + "0.05,nan\n" + rows(20)),
             Catch::Contains("nan.csv:7:") && Catch::Contains("acceleration: 'nan' is not a finite number"));
  CHECK_THAT(refusal("inf.csv", header + "inf,0\n" + rows(20)),
             Catch::Contains("inf.csv:2:") && Catch::Contains("time: 'inf' is not a finite number"));
  CHECK_THAT(refusal("three.csv", header + rows(3) + "0.03,1,2\n"),
             Catch::Contains("three.csv:5:") && Catch::Contains("expected 2 columns") && Catch::Contains("got 3"));
  CHECK_THAT(refusal("one.csv", header + "0.5\n"), Catch::Contains("one.csv:2:") && Catch::Contains("got 1"));
  CHECK_THAT(refusal("trailing.csv", header + "0,1,\n"), Catch::Contains("trailing.csv:2:") && Catch::Contains("got 3"));
  CHECK_THAT(refusal("word.csv", header + rows(2) + "0.02,abc\n"),
             Catch::Contains("word.csv:4:") && Catch::Contains("'abc' is not a number"));
  CHECK_THAT(refusal("unit.csv", header + rows(2) + "0.02,1.5m\n"), Catch::Contains("unit.csv:4:"));
  CHECK_THAT(refusal("empty-field.csv", header + ",1\n"), Catch::Contains("empty field"));
  CHECK_THAT(refusal("header.csv", "time,acc\n" + rows(20)),
             Catch::Contains("header.csv:1:") && Catch::Contains("expected the header t_s,a_m_s2"));
  CHECK_THAT(refusal("no-header.csv", rows(20)), Catch::Contains("no-header.csv:1:") && Catch::Contains("header"));
  CHECK_THAT(refusal("nothing.csv", "# only a comment\n"), Catch::Contains("no header"));
  CHECK_THAT(refusal("few.csv", header + rows(5)), Catch::Contains("got 5 samples") && Catch::Contains("at least 16"));
  // A step 10 % long at the 12th sample (line 13): off the uniform grid.
  std::string uneven = header + rows(11);
  for (int k = 11; k < 30; ++k) uneven += std::to_string(0.001 + 0.01 * k) + ",0\n";
  CHECK_THAT(refusal("uneven.csv", uneven), Catch::Contains("uneven.csv:13:") && Catch::Contains("uniform sampling"));
  CHECK_THROWS_WITH(scenario::read_acceleration_record("/nonexistent/x.csv", "shaking.record"),
                    Catch::Contains("shaking.record") && Catch::Contains("does not exist"));
}

TEST_CASE("printed times that round off the grid are accepted and a non-uniform record is resampled on request",
          "[scenario][record]") {
  // dt = 1/300 s printed with 5 decimals: steps jitter by up to 1e-5 s = 0.3 % of dt.
  std::ostringstream rounded;
  rounded << "t_s,a_m_s2\n";
  for (int k = 0; k < 50; ++k) rounded << std::fixed << std::setprecision(5) << k / 300.0 << ",1\n";
  CHECK(scenario::read_acceleration_record(write_temp("rounded.csv", rounded.str()), "r").size() == 50);
  // Steps of 0.01 s then 0.02 s: refused by default, resampled at the median step (0.01 s) on request.
  std::ostringstream two_rates;
  two_rates << "t_s,a_m_s2\n";
  for (int k = 0; k <= 20; ++k) two_rates << 0.01 * k << ',' << 2.0 * 0.01 * k << '\n';
  for (int k = 1; k <= 5; ++k) two_rates << 0.2 + 0.02 * k << ',' << 2.0 * (0.2 + 0.02 * k) << '\n';
  const auto path = write_temp("two-rates.csv", two_rates.str());
  CHECK_THROWS_AS(scenario::read_acceleration_record(path, "r"), rheology::InputError);
  scenario::RecordReadOptions options;
  options.resample_non_uniform = true;
  const auto r = scenario::read_acceleration_record(path, "r", options);
  CHECK(r.time_step() == Approx(0.01));
  CHECK(r.size() == 31);
  for (std::size_t k = 0; k < r.size(); ++k) CHECK(r.a[k] == Approx(2.0 * r.t[k]));  // a linear signal is kept exactly
  CHECK_NOTHROW(r.validate("r"));
}

TEST_CASE("a written record reads back to the same numbers", "[scenario][record]") {
  scenario::AccelerationRecord r;
  for (int k = 0; k < 40; ++k) {
    r.t.push_back(0.1 + k / 128.0);
    r.a.push_back(std::exp(-0.1 * k) * std::cos(0.7 * k) / 3.0);
  }
  const auto path = write_temp("round-trip.csv", "");
  scenario::write_acceleration_record(path, r, {"written by a test", "second line"});
  const auto back = scenario::read_acceleration_record(path, "r");
  CHECK(back.t == r.t);
  CHECK(back.a == r.a);
  std::ifstream in(path);
  std::string first;
  std::getline(in, first);
  CHECK(first == "# written by a test");
}

TEST_CASE("integrating a cosine record gives its velocity and displacement", "[scenario][record]") {
  // a = a0 cos(w t): v = (a0/w) sin(w t), u = (a0/w^2)(1 - cos(w t)) from rest.
  const double a0 = 2.0, w = 2.0 * std::numbers::pi * 1.5, dt = 1e-3;
  scenario::AccelerationRecord r;
  for (int k = 0; k <= 4000; ++k) {
    r.t.push_back(k * dt);
    r.a.push_back(a0 * std::cos(w * k * dt));
  }
  const auto g = scenario::integrate_record(r);
  for (std::size_t k : {std::size_t{777}, std::size_t{2500}, std::size_t{4000}}) {
    CHECK(g.velocity[k] == Approx(a0 / w * std::sin(w * r.t[k])).margin(1e-5));
    CHECK(g.displacement[k] == Approx(a0 / (w * w) * (1.0 - std::cos(w * r.t[k]))).margin(1e-6));
  }
  CHECK(g.peak_velocity == Approx(a0 / w).epsilon(1e-4));
  CHECK(g.peak_displacement == Approx(2.0 * a0 / (w * w)).epsilon(1e-4));
}

TEST_CASE("baseline corrections remove an offset and a drift, each what it promises", "[scenario][record][baseline]") {
  // A 2 Hz tone plus an offset c and a linear drift e t: raw, the ground would end moving at ~c T + e T^2 / 2.
  const double w = 2.0 * std::numbers::pi * 2.0, dt = 5e-3, c = 0.05, e = 0.01, T = 10.0;
  scenario::AccelerationRecord r;
  for (int k = 0; k <= static_cast<int>(T / dt + 0.5); ++k) {
    const double t = k * dt;
    r.t.push_back(t);
    r.a.push_back(std::sin(w * t) + c + e * t);
  }
  const double v_raw = scenario::integrate_record(r).velocity.back();
  CHECK(v_raw == Approx(c * T + 0.5 * e * T * T).epsilon(0.02));

  // mean: the ground ends at rest (to round-off), whatever the rest of the record.
  const auto m = scenario::correct_baseline(r, scenario::BaselineCorrection::mean);
  CHECK(std::abs(scenario::integrate_record(m).velocity.back()) < 1e-12);

  // The least-squares slope of s -> v(s) over [0, 1].
  const auto slope = [](const scenario::AccelerationRecord& rec) {
    const auto v = scenario::integrate_record(rec).velocity;
    double s1 = 0, s2 = 0, sv = 0, ssv = 0;
    const double n = static_cast<double>(v.size());
    for (std::size_t k = 0; k < v.size(); ++k) {
      const double s = (rec.t[k] - rec.t.front()) / rec.duration();
      s1 += s; s2 += s * s; sv += v[k]; ssv += s * v[k];
    }
    return (n * ssv - s1 * sv) / (n * s2 - s1 * s1);
  };
  // velocity-linear: no linear trend left in v; on a record with an offset only, the offset is what it removes.
  const auto l = scenario::correct_baseline(r, scenario::BaselineCorrection::velocity_linear);
  CHECK(std::abs(slope(l)) < 1e-10);
  scenario::AccelerationRecord offset_only = r;
  for (std::size_t k = 0; k < r.size(); ++k) offset_only.a[k] = std::sin(w * r.t[k]) + c;
  const auto lo = scenario::correct_baseline(offset_only, scenario::BaselineCorrection::velocity_linear);
  CHECK(offset_only.a[100] - lo.a[100] == Approx(c).epsilon(0.01));
  // velocity-quadratic: removes the drift too (the tone is what is left, within 1 % of its amplitude), and
  // applying it again changes nothing (no quadratic trend left).
  const auto q = scenario::correct_baseline(r, scenario::BaselineCorrection::velocity_quadratic);
  double worst = 0.0;
  for (std::size_t k = 0; k < r.size(); ++k) worst = std::max(worst, std::abs(q.a[k] - std::sin(w * r.t[k])));
  CHECK(worst < 0.01);
  const auto qq = scenario::correct_baseline(q, scenario::BaselineCorrection::velocity_quadratic);
  for (std::size_t k : {std::size_t{0}, r.size() / 2, r.size() - 1}) CHECK(qq.a[k] == Approx(q.a[k]).margin(1e-12));
  // none is the record itself.
  CHECK(scenario::correct_baseline(r, scenario::BaselineCorrection::none).a == r.a);

  CHECK(scenario::parse_baseline_correction("velocity-linear", "motion.baseline") ==
        scenario::BaselineCorrection::velocity_linear);
  CHECK_THROWS_WITH(scenario::parse_baseline_correction("detrend", "motion.baseline"),
                    Catch::Contains("motion.baseline") && Catch::Contains("velocity-quadratic"));
}
