#pragma once
// Tangential model "none": frictionless grains. The kernel compiles out all tangential and rotational work.
namespace vibrheo::dem::contact {

struct NoTangential {
  static constexpr const char* name = "none";
  static constexpr bool active = false;
};

}  // namespace vibrheo::dem::contact
