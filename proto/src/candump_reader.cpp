#include <linux/can/error.h>

#include <charconv>
#include <cstring>

#include "stickslip/common/error.hpp"
#include "stickslip/proto/candump_log.hpp"

namespace stickslip::proto {

namespace {
int hex_digit(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
bool parse_hex(std::string_view s, uint32_t& v) noexcept {
  v = 0;
  for (char c : s) {
    const int d = hex_digit(c);
    if (d < 0) return false;
    v = (v << 4) | static_cast<uint32_t>(d);
  }
  return !s.empty();
}
}  // namespace

const char* parse_candump_line(std::string_view line, LogRecord& rec) noexcept {
  rec = LogRecord{};
  // "(sec.usec)"
  if (line.empty() || line[0] != '(') return "expected '(' and a timestamp";
  const auto close = line.find(')');
  const auto dot = line.find('.');
  if (close == std::string_view::npos || dot == std::string_view::npos || dot > close)
    return "bad timestamp, expected (seconds.microseconds)";
  uint64_t sec = 0, usec = 0;
  const std::string_view us = line.substr(dot + 1, close - dot - 1);
  auto r1 = std::from_chars(line.data() + 1, line.data() + dot, sec);
  auto r2 = std::from_chars(us.data(), us.data() + us.size(), usec);
  if (r1.ec != std::errc{} || r1.ptr != line.data() + dot || r2.ec != std::errc{} ||
      r2.ptr != us.data() + us.size() || us.size() != 6)
    return "bad timestamp, expected (seconds.microseconds) with 6 digits";
  if (sec >= 18446744073u) return "timestamp too large (nanoseconds must fit in 64 bits)";
  rec.timestamp_ns = sec * 1000000000u + usec * 1000u;
  // " ifname "
  std::string_view rest = line.substr(close + 1);
  if (rest.empty() || rest[0] != ' ') return "expected ' ' after the timestamp";
  rest.remove_prefix(1);
  const auto sp = rest.find(' ');
  if (sp == 0 || sp == std::string_view::npos || sp >= IFNAMSIZ) return "bad interface name";
  for (char c : rest.substr(0, sp))
    if (static_cast<unsigned char>(c) <= 0x20 || c == 0x7f)
      return "bad interface name (control character)";
  std::memcpy(rec.ifname, rest.data(), sp);
  rest.remove_prefix(sp + 1);
  while (!rest.empty() && (rest.back() == '\r' || rest.back() == ' ')) rest.remove_suffix(1);
  // "id#data"
  const auto hash = rest.find('#');
  if (hash == std::string_view::npos) return "expected id#data";
  uint32_t id = 0;
  if (!parse_hex(rest.substr(0, hash), id)) return "bad CAN id (hex digits expected)";
  if (hash == 3) {
    if (id > CAN_SFF_MASK) return "standard id above 0x7FF";
    rec.frame.can_id = id;
  } else if (hash == 8) {
    if ((id & CAN_ERR_FLAG) && (id & (CAN_EFF_FLAG | CAN_RTR_FLAG)))
      return "error-frame id with extended/remote flag bits set";
    rec.frame.can_id = (id & CAN_ERR_FLAG) ? id : (id & CAN_EFF_MASK) | CAN_EFF_FLAG;
    if (!(id & CAN_ERR_FLAG) && id > CAN_EFF_MASK) return "extended id above 0x1FFFFFFF";
  } else {
    return "CAN id must have 3 (standard) or 8 (extended) hex digits";
  }
  std::string_view data = rest.substr(hash + 1);
  if (!data.empty() && data[0] == '#') return "CAN FD frames (id##flags) are not supported";
  if (!data.empty() && (data[0] == 'R' || data[0] == 'r')) {
    rec.frame.can_id |= CAN_RTR_FLAG;
    if (data.size() > 2) return "remote frame: expected id#R or id#R<len>";
    if (data.size() == 2) {
      const int len = hex_digit(data[1]);
      if (len < 0 || len > 8) return "remote frame length must be 0..8";
      rec.frame.len = static_cast<uint8_t>(len);
    }
    return nullptr;
  }
  unsigned n = 0;
  for (std::size_t i = 0; i < data.size();) {
    if (data[i] == '.') {
      ++i;
      continue;
    }
    if (data[i] == '_') return "len8_dlc suffix (_) is not supported";
    if (i + 1 >= data.size()) return "odd number of data hex digits";
    const int hi = hex_digit(data[i]), lo = hex_digit(data[i + 1]);
    if (hi < 0 || lo < 0) return "bad data byte (hex digits expected)";
    if (n == CAN_MAX_DLEN) return "more than 8 data bytes";
    rec.frame.data[n++] = static_cast<uint8_t>(hi << 4 | lo);
    i += 2;
  }
  rec.frame.len = static_cast<uint8_t>(n);
  return nullptr;
}

CandumpLogReader::CandumpLogReader(const std::string& path) : path_(path), in_(path) {
  if (!in_) throw InputError(path, std::string("cannot open bus log: ") + std::strerror(errno));
}

bool CandumpLogReader::next(LogRecord& rec) {
  while (std::getline(in_, line_)) {
    ++line_no_;
    if (line_.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (const char* err = parse_candump_line(line_, rec))
      throw InputError(path_ + ":" + std::to_string(line_no_), err);
    return true;
  }
  return false;
}

}  // namespace stickslip::proto
