#pragma once
// Tangential model "none": frictionless grains. The kernel compiles out all tangential and rotational work.
#include <stdexcept>
#include <string>

#include "vibrheo/dem/contact_model.hpp"

namespace vibrheo::dem::contact {

struct NoTangential {
  static constexpr const char* name = "none";
  static constexpr bool active = false;
  static constexpr int history_width = 0;

  static void check(const ContactModelSpec& s) {
    if (s.mu_g > 0.0)
      throw std::invalid_argument("contact.mu_g: got " + std::to_string(s.mu_g) +
                                  " with tangential \"none\"; use tangential \"cundall_strack\" for friction");
  }
  template <class Normal>
  static NoTangential from(const ContactModelSpec&, const Normal&) {
    return {};
  }
};

}  // namespace vibrheo::dem::contact
