// Code built once per ISA (renderer and intersector kernels alike) is reached through one
// switch: ForIsa(isa, f) calls f with the ISA as a compile-time constant.
#pragma once

#include <type_traits>

#include "accel/isa.h"

namespace rowtrace {

template <Isa I>
using IsaConstant = std::integral_constant<Isa, I>;

template <typename F>
decltype(auto) ForIsa(Isa isa, F&& f) {
  switch (isa) {
    case Isa::kAvx2:
      return f(IsaConstant<Isa::kAvx2>{});
    case Isa::kAvx512:
      return f(IsaConstant<Isa::kAvx512>{});
    case Isa::kSse42:
      break;
  }
  return f(IsaConstant<Isa::kSse42>{});
}

}  // namespace rowtrace
