// A host source that reaches into the software backend: check_host_includes.cmake must refuse it
// (test host_includes_check_refuses_internals). Never compiled.
#include "leapcast/renderer.hpp"
#include "zbuffer.hpp"
