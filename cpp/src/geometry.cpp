// Mirror of src/swmr/core/geometry.py: the functions are inline in swmr/geometry.hpp (they run in
// the O(N^2) pair loop of eq. 9); this unit checks the header compiles on its own.
#include "swmr/geometry.hpp"
