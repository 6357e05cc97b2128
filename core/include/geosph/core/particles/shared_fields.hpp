#pragma once
// Fields one module writes and another reads, declared once: the solid owns them, the pore water
// (fluid) and the coupling read them. solid::field and fluid::field name these same constants
// (using-declarations), so a field renamed or removed here changes both or fails to compile in
// both, instead of one module asking for a name the other no longer writes (a FieldLayoutError
// at run time). Their element types are in the comments; ParticleSet::get checks them.
// (review 2026-12-20 item 11; issue 21)

namespace geosph::field {
inline constexpr const char* deformation_gradient = "F";  // Mat<D>: the solid's F
inline constexpr const char* material = "material";       // Index: into the solid's material table
inline constexpr const char* kinematic = "kinematic";     // Index: solid::ParticleKind (0 deformable, 1 tool, 2 membrane)
inline constexpr const char* fixed = "fixed";             // Index: bit k, velocity component k held at zero
/// Optional force per particle [N] added to the solid's internal force (seepage force,
/// pore-pressure gradient, an external model's load): present only when a caller adds it.
inline constexpr const char* external_force = "f_ext";   // Vec<D>
}  // namespace geosph::field
