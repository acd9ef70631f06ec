// Scenario layouts drawn at load time (docs/navigation.md, "Layouts"): the centre line of
// each random path region (sim/path_layout.hpp) from its layout_seed (else the scenario's
// seed), its seeded patches and obstacles appended to terrain.regions, and the start pose
// derived from the first path when platform.start_on_path is set. Then the checks that
// need the drawn layout: the start pose must lie on the terrain and no untraversable patch
// may cover it.
#pragma once

#include "app/scenario.hpp"

namespace roughscan::app {

// Draws the layouts and derives the start pose in place. Throws core::ConfigError naming
// the key and value (a bend radius the generator cannot draw, a width outside the terrain,
// a start pose off the terrain, a patch covering the start).
void ResolveLayouts(Scenario& scenario);

}  // namespace roughscan::app
