#include "kincal/model/robot.hpp"
