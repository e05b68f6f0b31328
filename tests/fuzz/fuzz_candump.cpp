// Fuzz target: the candump -L log reader (parse_candump_line, CandumpLogReader).
//
// Input: the text of a bus log.
// Invariants:
//  - an accepted line gives a well-formed record: a non-empty, terminated interface name
//    without spaces; len <= 8; a standard id <= 0x7FF or an extended id <= 0x1FFFFFFF; no data
//    in a remote frame;
//  - an accepted record survives the writer: format_candump_line then parse_candump_line gives
//    the same record (timestamp, interface, id and flags, len, data), so nothing the reader
//    accepts is silently changed (e.g. a timestamp that overflows);
//  - CandumpLogReader over the same text as a file yields exactly the records of the accepted
//    lines, skips blank lines, and throws stickslip::InputError "<path>:<line>" at the first bad
//    line (nothing else is ever thrown).
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "fuzz_check.hpp"
#include "stickslip/common/error.hpp"
#include "stickslip/proto/candump_log.hpp"

using namespace stickslip::proto;

namespace {

bool same_record(const LogRecord& a, const LogRecord& b) {
  return a.timestamp_ns == b.timestamp_ns && std::strncmp(a.ifname, b.ifname, IFNAMSIZ) == 0 &&
         a.frame.can_id == b.frame.can_id && a.frame.len == b.frame.len &&
         std::memcmp(a.frame.data, b.frame.data, CAN_MAX_DLEN) == 0;
}

std::string show(const LogRecord& r) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "ts=%llu if=%.16s id=%08x len=%u data=%02x%02x%02x%02x%02x%02x%02x%02x",
                static_cast<unsigned long long>(r.timestamp_ns), r.ifname, r.frame.can_id,
                r.frame.len, r.frame.data[0], r.frame.data[1], r.frame.data[2], r.frame.data[3],
                r.frame.data[4], r.frame.data[5], r.frame.data[6], r.frame.data[7]);
  return buf;
}

void check_record(const LogRecord& r, std::string_view line) {
  const std::size_t ifl = strnlen(r.ifname, IFNAMSIZ);
  FUZZ_CHECK(ifl > 0 && ifl < IFNAMSIZ, "bad interface name length %zu", ifl);
  FUZZ_CHECK(std::memchr(r.ifname, ' ', ifl) == nullptr, "space in interface name");
  FUZZ_CHECK(r.frame.len <= CAN_MAX_DLEN, "len %u", r.frame.len);
  const uint32_t id = r.frame.can_id;
  if (!(id & CAN_ERR_FLAG)) {
    if (id & CAN_EFF_FLAG)
      FUZZ_CHECK((id & ~(CAN_EFF_FLAG | CAN_RTR_FLAG)) <= CAN_EFF_MASK, "extended id %08x", id);
    else
      FUZZ_CHECK((id & ~CAN_RTR_FLAG) <= CAN_SFF_MASK, "standard id %08x", id);
  }
  if (id & CAN_RTR_FLAG) {
    static const uint8_t zero[CAN_MAX_DLEN] = {};
    FUZZ_CHECK(std::memcmp(r.frame.data, zero, CAN_MAX_DLEN) == 0, "data in a remote frame");
  }
  // Round trip through the writer.
  char buf[128];
  const std::size_t n = format_candump_line(r.frame, r.timestamp_ns, r.ifname, buf, sizeof buf);
  FUZZ_CHECK(n > 0 && buf[n - 1] == '\n', "writer refused an accepted record: %s", show(r).c_str());
  LogRecord back;
  const char* err = parse_candump_line(std::string_view(buf, n - 1), back);
  FUZZ_CHECK(err == nullptr, "reader refuses the writer's line \"%.*s\": %s",
             static_cast<int>(n - 1), buf, err);
  FUZZ_CHECK(same_record(r, back),
             "record changed through the writer:\n  line   \"%.*s\"\n  parsed %s\n  "
             "written \"%.*s\"\n  reread %s",
             static_cast<int>(line.size() > 200 ? 200 : line.size()), line.data(), show(r).c_str(),
             static_cast<int>(n - 1), buf, show(back).c_str());
}

// The reader opens a path: give it an in-memory file (memfd), rewritten for every input.
int scratch_fd() {
  static const int fd = [] {
    const int f = memfd_create("stickslip-fuzz-candump", MFD_CLOEXEC);
    FUZZ_CHECK(f >= 0, "memfd_create failed");
    return f;
  }();
  return fd;
}

std::string scratch_file(const uint8_t* data, size_t size) {
  const int fd = scratch_fd();
  FUZZ_CHECK(ftruncate(fd, 0) == 0, "ftruncate failed");
  size_t done = 0;
  while (done < size) {
    const ssize_t w = pwrite(fd, data + done, size - done, static_cast<off_t>(done));
    FUZZ_CHECK(w > 0, "cannot write the scratch file");
    done += static_cast<size_t>(w);
  }
  return "/proc/self/fd/" + std::to_string(fd);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);

  // Expected reader behaviour, line by line (std::getline splits on '\n').
  struct Expect {
    std::size_t bad_line = 0;  // 0: none
    std::size_t records = 0;
  } want;
  std::size_t line_no = 0;
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    LogRecord rec;
    if (const char* err = parse_candump_line(line, rec)) {
      FUZZ_CHECK(*err != '\0', "empty error message");
      if (line.find_first_not_of(" \t\r") != std::string_view::npos && want.bad_line == 0)
        want.bad_line = line_no;
    } else {
      check_record(rec, line);
      if (want.bad_line == 0) ++want.records;
    }
  }

  // The file reader over the same bytes.
  const std::string path = scratch_file(data, size);
  std::size_t got = 0;
  try {
    CandumpLogReader reader(path);
    LogRecord rec;
    std::size_t pos = 0, n = 0;
    while (reader.next(rec)) {
      ++got;
      // The same record as parsing its line directly.
      while (true) {
        std::size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        const std::string_view line = text.substr(pos, end - pos);
        pos = end + 1;
        ++n;
        if (line.find_first_not_of(" \t\r") == std::string_view::npos) continue;
        LogRecord direct;
        FUZZ_CHECK(parse_candump_line(line, direct) == nullptr && same_record(direct, rec),
                   "reader record %zu differs from parsing line %zu", got, n);
        FUZZ_CHECK(reader.line_number() == n, "line_number %zu, expected %zu",
                   reader.line_number(), n);
        break;
      }
    }
    FUZZ_CHECK(want.bad_line == 0, "reader accepted the bad line %zu", want.bad_line);
  } catch (const stickslip::InputError& e) {
    FUZZ_CHECK(want.bad_line != 0, "reader threw on a good log: %s", e.what());
    const std::string where = path + ":" + std::to_string(want.bad_line);
    FUZZ_CHECK(e.where() == where, "reader error at %s, expected %s", e.where().c_str(),
               where.c_str());
  }
  FUZZ_CHECK(got == want.records, "reader gave %zu records, expected %zu", got, want.records);
  return 0;
}
