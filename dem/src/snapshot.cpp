#include "vibrheo/dem/snapshot.hpp"

#include <sstream>

#include "vibrheo/rheology/atomic_write.hpp"

namespace vibrheo::dem {

void write_vtk_snapshot(const Simulation& sim, const std::string& path) {
  const auto& p = sim.particles();
  const auto& box = sim.box();
  const std::size_t n = p.size();
  std::ostringstream out;
  out.precision(9);
  out << "# vtk DataFile Version 3.0\nvibrheo shear cell, t = " << sim.time() << " d sqrt(rho/p), box " << box.Lx
      << " x " << box.Ly << " (periodic in x, y)\nASCII\nDATASET POLYDATA\nPOINTS " << n << " double\n";
  for (std::size_t i = 0; i < n; ++i) out << box.fold_x(p.x[i]) << ' ' << box.fold_y(p.y[i]) << ' ' << p.z[i] << '\n';
  out << "VERTICES " << n << ' ' << 2 * n << '\n';
  for (std::size_t i = 0; i < n; ++i) out << "1 " << i << '\n';
  out << "POINT_DATA " << n << "\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < n; ++i) out << p.radius[i] << '\n';
  out << "SCALARS id int 1\nLOOKUP_TABLE default\n";  // identity: the engine reorders particles
  for (std::size_t i = 0; i < n; ++i) out << p.id[i] << '\n';
  out << "SCALARS body int 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < n; ++i) out << p.body[i] << '\n';
  out << "VECTORS velocity double\n";
  for (std::size_t i = 0; i < n; ++i) out << p.vx[i] << ' ' << p.vy[i] << ' ' << p.vz[i] << '\n';
  rheology::write_file_atomically(path, out.str());
}

}  // namespace vibrheo::dem
