// nomoto keygen: a rig's secret key for the signed loop (README, "Trust and exposure").
//
//   FILE <-- 32 random bytes (libsodium), 64 hex digits, mode 0600
#include <cstdio>

#include "../verb.hpp"
#include "nomoto/lcm/signing.hpp"

namespace nomoto::cli {
namespace {

class KeygenVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* k = app.add_subcommand("keygen", "write a new secret key for a signed loop (--key FILE for every process "
                                           "and for run, convert, fit, diagnose); mode 0600, never overwritten");
    k->add_option("file", path_, "the key file to create")->required();
    return k;
  }
  int run() override {
    write_new_key(path_);
    std::printf("wrote a new key to %s (mode 0600): give it to every process of the rig as --key %s; "
                "keep it off the network and out of recordings\n",
                path_.c_str(), path_.c_str());
    return 0;
  }

 private:
  std::string path_;
};

}  // namespace
NOMOTO_REGISTER_VERB(keygen, 85, KeygenVerb);
}  // namespace nomoto::cli
