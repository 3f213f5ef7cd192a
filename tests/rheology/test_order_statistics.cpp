// The sample quantiles (order_statistics.hpp): nearest rank at round(p (n - 1)), the median of odd and even
// samples, whatever the order of the input; empty samples and p outside [0, 1] refused.
#include <catch2/catch.hpp>
#include <algorithm>
#include <random>
#include <stdexcept>
#include <vector>

#include "vibrheo/rheology/order_statistics.hpp"

using namespace vibrheo::rheology;

TEST_CASE("quantile and median of shuffled samples are the sorted sample's ranks", "[statistics]") {
  std::vector<double> v(41);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<double>(i) * 0.5;  // sorted: 0, 0.5, ..., 20
  std::mt19937 rng(3);
  std::shuffle(v.begin(), v.end(), rng);
  CHECK(quantile(v, 0.0) == 0.0);
  CHECK(quantile(v, 1.0) == 20.0);
  CHECK(quantile(v, 0.025) == 0.5);   // index round(0.025 * 40) = 1
  CHECK(quantile(v, 0.975) == 19.5);  // index 39
  CHECK(quantile(v, 0.5) == 10.0);
  CHECK(median(v) == 10.0);
  v.push_back(100.0);                 // 42 elements: the middle ones are 10 and 10.5
  std::shuffle(v.begin(), v.end(), rng);
  CHECK(median(v) == Approx(10.25));
  CHECK(median({3.0}) == 3.0);
  CHECK(median({4.0, 1.0}) == 2.5);
  CHECK_THROWS_AS(quantile({}, 0.5), std::invalid_argument);
  CHECK_THROWS_AS(quantile({1.0}, 1.5), std::invalid_argument);
  CHECK_THROWS_AS(median({}), std::invalid_argument);
  // The rank itself, for callers that need which element (the field scenario's law draws).
  CHECK(quantile_rank(41, 0.025) == 1);
  CHECK(quantile_rank(41, 0.975) == 39);
  CHECK(quantile_rank(2, 0.5) == 1);  // round(0.5): halves up
  CHECK(quantile_rank(1, 0.3) == 0);
  CHECK_THROWS_AS(quantile_rank(0, 0.5), std::invalid_argument);
  CHECK_THROWS_AS(quantile_rank(5, -0.1), std::invalid_argument);
}
