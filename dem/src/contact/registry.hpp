#pragma once
// The contact sub-models the engine knows, by part. Each lives in its own header and declares there its name,
// its checks of the spec (`check`), how it is built from the spec (`from`) and what it derives (stiffness,
// history width, time scales, the damping it refuses); make_contact_model composes the named three into one
// compiled kernel. Adding a model is adding its header and its name to one list here.
#include <string>
#include <vector>

#include "damping_mean_pair.hpp"
#include "damping_per_pair.hpp"
#include "normal_hertz.hpp"
#include "normal_linear.hpp"
#include "tangential_cundall_strack.hpp"
#include "tangential_none.hpp"

namespace vibrheo::dem::contact {

template <class... Models>
struct ModelList {
  static std::vector<std::string> names() { return {Models::name...}; }
};

using NormalModels = ModelList<LinearNormal, HertzNormal>;
using DampingModels = ModelList<MeanPairDamping, PerPairDamping>;
using TangentialModels = ModelList<NoTangential, CundallStrack>;

}  // namespace vibrheo::dem::contact
