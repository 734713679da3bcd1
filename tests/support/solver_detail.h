#pragma once
// The solver's internals its unit tests exercise directly (kolsky::solver::detail, solver/src/;
// CMake target kolsky_solver_detail): the block kernels and co-rotation, the node groups and
// breaking check of the shared-nodes mode, the crack interfaces, the contact broad phase, and
// the loop's steps (state, interface models, platens, frame schedule).
// Not an API: the public one is solver/include/kolsky/solver/.
#include "contact_system.h"
#include "crack_interfaces.h"
#include "interface_model.h"
#include "kernel.h"
#include "platen.h"
#include "run_output.h"
#include "shared_nodes.h"
#include "step_state.h"
