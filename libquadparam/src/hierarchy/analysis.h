#pragma once
// Multiresolution analysis of the resampled levels (§4.3 of Boier-Martin, Rushmeier & Jin, SGP
// 2004): the levels fitted by the progressive resampling become a hierarchy of control meshes and
// details (restriction from the finest level down, details in local frames, multires.cpp), stored
// as the synthesis of levels[0] and the details. Private, internal.
#include "quadparam/hierarchy/hierarchy.h"
#include "quadparam/mesh/types.h"

#include "hierarchy/multires_internal.h"

#include <chrono>
#include <vector>

namespace quadparam::hierarchy_detail {

//! The hierarchy of levels (levels[k + 1] of the topology ops.steps[k] refines levels[k] into): face
//! maps from ops, then analysis and synthesis, so that the returned levels are levels[0] + details
//! (a hierarchy reloaded from a .qph file is bit-identical). Logs when each is done, in seconds since
//! start. Deterministic at any thread count.
Hierarchy analyze_levels(std::vector<PolyMesh> levels, const LevelOperators& ops, const LogCallback& log,
                         std::chrono::steady_clock::time_point start);

} // namespace quadparam::hierarchy_detail
