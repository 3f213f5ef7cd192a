// SUNDIALS' warnings are caught from stderr and condensed to one line each; other text passes through.
#include <catch2/catch.hpp>
#include <cstdio>
#include <string>

#include "vibrheo/fem/solver_messages.hpp"

using namespace vibrheo::fem;

TEST_CASE("SUNDIALS message blocks are split into one line each and other text is kept", "[fem][solver_messages]") {
  const std::string text =
      "before\n"
      "\n[IDASLS WARNING]  idaLsPerf\n  Warning: at t = 2.48011, poor iterative algorithm performance. "
      "Nonlinear convergence failure rate is 1.000000e+00.\n\n"
      "\n[IDA ERROR]  IDASolve\n  At t = 3.5 and h = 1e-12, the corrector convergence failed repeatedly\n"
      "  or with |h| = hmin.\n\n"
      "after\n";
  std::string other;
  const auto messages = split_sundials_messages(text, other);
  REQUIRE(messages.size() == 2);
  CHECK(messages[0] ==
        "IDASLS WARNING idaLsPerf: at t = 2.48011, poor iterative algorithm performance. Nonlinear convergence "
        "failure rate is 1.000000e+00.");
  CHECK(messages[1] ==
        "IDA ERROR IDASolve: At t = 3.5 and h = 1e-12, the corrector convergence failed repeatedly or with |h| = hmin.");
  CHECK(other.find("before") != std::string::npos);
  CHECK(other.find("after") != std::string::npos);
  CHECK(other.find("IDASLS") == std::string::npos);

  std::string none;
  CHECK(split_sundials_messages("plain text only\n", none).empty());
  CHECK(none == "plain text only\n");
}

TEST_CASE("StderrCapture catches what is written to stderr while it lives", "[fem][solver_messages]") {
  std::vector<std::string> caught;
  {
    StderrCapture capture;
    std::fprintf(stderr, "\n[IDASLS WARNING]  idaLsPerf\n  Warning: at t = 1, poor iterative algorithm performance.\n\n");
    caught = capture.finish();
  }
  REQUIRE(caught.size() == 1);
  CHECK(caught[0] == "IDASLS WARNING idaLsPerf: at t = 1, poor iterative algorithm performance.");
  // stderr is usable again after the capture (a second capture sees only its own text).
  StderrCapture second;
  std::fprintf(stderr, "\n[IDA WARNING]  IDASolve\n  t + h = t on the next step.\n\n");
  const auto again = second.finish();
  REQUIRE(again.size() == 1);
  CHECK(again[0].find("IDA WARNING IDASolve") == 0);
}

TEST_CASE("repeated solver messages are condensed to one line with their count and time range",
          "[fem][solver_messages]") {
  const std::vector<std::string> messages = {
      "IDASLS WARNING idaLsPerf: at t = 2.48011, poor iterative algorithm performance. Rate is 1.000000e+00.",
      "IDA WARNING IDASolve: t + h = t on the next step.",
      "IDASLS WARNING idaLsPerf: at t = 2.49022, poor iterative algorithm performance. Rate is 9.000000e-01.",
      "IDASLS WARNING idaLsPerf: at t = 3.1, poor iterative algorithm performance. Rate is 1.000000e+00."};
  const auto c = condense_solver_messages(messages);
  REQUIRE(c.size() == 2);
  CHECK(c[0] == "3 x IDASLS WARNING idaLsPerf (t = 2.48 - 3.1): poor iterative algorithm performance. Rate is "
                "1.000000e+00. (first of them)");
  CHECK(c[1] == messages[1]);
  CHECK(condense_solver_messages({}).empty());
  // Labels of the runs they came from stay apart (the numbers of a label are not blanked), and a time that
  // is not a number does not throw.
  const auto labelled = condense_solver_messages(
      {"2.5 % law draw: IDASLS WARNING idaLsPerf: at t = 1, poor performance.",
       "97.5 % law draw: IDASLS WARNING idaLsPerf: at t = 2, poor performance.",
       "97.5 % law draw: IDASLS WARNING idaLsPerf: at t = 3, poor performance.",
       "nominal law: IDA ERROR IDASolve: at t = -nan, the corrector failed.",
       "nominal law: IDA ERROR IDASolve: at t = 4, the corrector failed."});
  REQUIRE(labelled.size() == 4);
  CHECK(labelled[0] == "2.5 % law draw: IDASLS WARNING idaLsPerf: at t = 1, poor performance.");
  CHECK(labelled[1] == "2 x 97.5 % law draw: IDASLS WARNING idaLsPerf (t = 2 - 3): poor performance. (first of them)");
  CHECK(labelled[2] == "nominal law: IDA ERROR IDASolve: at t = -nan, the corrector failed.");
  CHECK(labelled[3] == "nominal law: IDA ERROR IDASolve: at t = 4, the corrector failed.");
}
