#pragma once
// A message as its receiver decodes it: encoded and unpacked, so at the DBC's resolution (what an
// in-process loop gives a controller to stand for the bus).
#include "stickslip/proto/rig_messages.hpp"

namespace stickslip::proto {

// False, m unchanged, where m does not encode (out of the signal's range).
template <class Msg>
bool as_decoded(Msg& m) noexcept {
  can_frame f{};
  Msg back{};
  if (encode(m, 0, f) != EncodeResult::Ok || unpack(f, back) != DecodeResult::Ok) return false;
  m = back;
  return true;
}

}  // namespace stickslip::proto
