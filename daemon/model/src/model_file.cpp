// The model files' shared reading (model_file.hpp).
#include "model_file.hpp"

#include <fstream>
#include <sstream>

#include "stickslip/common/error.hpp"

namespace stickslip::model::detail {

std::string read_model_file(const std::filesystem::path& path, const std::string& why_missing) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), why_missing);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Head read_head(const ConfigTable& root, const HeadCheck& c) {
  Head h;
  h.format = static_cast<int>(root.integer_in("format", 0, 1000000));
  if (h.format != c.format)
    root.fail("format", "is version " + std::to_string(h.format) + ", this program reads version " +
                            std::to_string(c.format) + " (re-run " + c.remedy + ")");
  h.config_name = root.string("config_name");
  h.config_hash = root.string("config_hash");
  if (!c.expected_config_hash.empty() && h.config_hash != c.expected_config_hash)
    root.fail("config_hash", "the " + c.what + " was commissioned from config '" + h.config_name +
                                 "' (hash " + h.config_hash + "), but this config's plant hashes to " +
                                 c.expected_config_hash + ": the plant changed since commissioning; re-run " +
                                 c.remedy);
  return h;
}

}  // namespace stickslip::model::detail
