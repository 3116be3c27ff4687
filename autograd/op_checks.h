// Argument checks shared by the op files: each throws ShapeError naming the op, so a default-constructed
// Variable passed by mistake reads "add: input 1 is undefined" instead of crashing.
#pragma once

#include <string>

#include "autograd/variable.h"

namespace affctx {

template <typename T>
void check_defined(const VariableT<T>& v, const char* op, int index = 0) {
  check_shape(v.defined(), op, "input " + std::to_string(index) + " is undefined");
}

}  // namespace affctx
