// A deliberate upward include: the model stage reaching into identification. The stage check
// must refuse this tree (the test stage_check_refuses_an_upward_include).
#pragma once

#include "kincal/identify/levenberg_marquardt.hpp"
