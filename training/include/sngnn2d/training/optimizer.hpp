// Optimisation, all of it: Adam and the learning-rate schedules (adam.hpp), checkpoints
// (checkpoint.hpp) and the data-parallel Trainer (trainer.hpp). Include the part you need, or
// this header for all three.
#pragma once

#include "sngnn2d/training/adam.hpp"
#include "sngnn2d/training/checkpoint.hpp"
#include "sngnn2d/training/trainer.hpp"
