#pragma once
/// \file snapshot.hpp
/// Particle snapshots as legacy VTK poly data (ParaView and OVITO open them):
/// points at the grain centres with their radius, velocity and body (-1 flow, 0 bottom wall,
/// 1 top wall).  In ParaView, a Glyph filter with "Sphere" scaled by `radius` draws the grains.

#include <string>

#include "vibrheo/dem/simulation.hpp"

namespace vibrheo::dem {

/// Writes the current state of `sim` to `path` atomically.
void write_vtk_snapshot(const Simulation& sim, const std::string& path);

}  // namespace vibrheo::dem
