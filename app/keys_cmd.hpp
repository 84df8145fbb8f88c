// `splitsph keys`: the case schema's documentation (src/config/case_schema.cpp).
//
//   splitsph keys                                  # the key table (Markdown) on stdout
//   splitsph keys --reference cases/reference.yaml --markdown docs/case_keys.md
//
// --reference writes cases/reference.yaml (every key commented, a valid case),
// --markdown docs/case_keys.md (one table row per key); tests/test_config.cpp
// fails when the committed files differ from what this writes.
#pragma once

#include <string>

namespace sph {

struct KeysOptions {
  std::string reference;  ///< file for cases/reference.yaml, "" = none
  std::string markdown;   ///< file for docs/case_keys.md, "" = none
};

/// Returns 0, or 1 when a file cannot be written (reported on stderr).
int keys_main(const KeysOptions& opt);

}  // namespace sph
