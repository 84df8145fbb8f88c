// `splitsph keys` (see the header).
#include "app/keys_cmd.hpp"

#include <cstdio>
#include <fstream>

#include "src/config.hpp"

namespace sph {

namespace {
bool write(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc);
  out << text;
  out.close();
  if (!out) std::fprintf(stderr, "splitsph keys: cannot write %s\n", path.c_str());
  return static_cast<bool>(out);
}
}  // namespace

int keys_main(const KeysOptions& opt) {
  try {
    if (opt.reference.empty() && opt.markdown.empty()) {
      std::fputs(case_keys_markdown().c_str(), stdout);
      return 0;
    }
    bool ok = true;
    if (!opt.reference.empty()) ok = write(opt.reference, case_reference_yaml()) && ok;
    if (!opt.markdown.empty()) ok = write(opt.markdown, case_keys_markdown()) && ok;
    return ok ? 0 : 1;
  } catch (const ConfigError& e) {  // the schema lacks an example, or its reference is no valid case
    std::fprintf(stderr, "splitsph keys: %s\n", e.what());
    return 1;
  }
}

}  // namespace sph
