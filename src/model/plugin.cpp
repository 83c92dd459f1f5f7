#include "nomoto/model/plugin.hpp"

#include <dlfcn.h>
#include <limits.h>
#include <stdlib.h>

#include <stdexcept>

namespace nomoto {

std::string load_plugin(const std::string& path) {
  // a path without a slash would be searched on the library path: make it relative
  const std::string where = path.find('/') == std::string::npos ? "./" + path : path;
  void* h = dlopen(where.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    const char* e = dlerror();
    throw std::runtime_error("plugin " + path + ": cannot be loaded: " + (e ? e : "unknown error"));
  }
  using AbiFn = int (*)();
  using EffectFn = EffectFactory (*)();
  auto abi = reinterpret_cast<AbiFn>(dlsym(h, "nomoto_plugin_abi_version"));
  auto eff = reinterpret_cast<EffectFn>(dlsym(h, "nomoto_plugin_effect"));
  if (!abi || !eff) {
    dlclose(h);
    throw std::runtime_error("plugin " + path +
                             ": not a nomoto effect plugin (no NOMOTO_PLUGIN_EFFECT: the symbols "
                             "nomoto_plugin_abi_version and nomoto_plugin_effect are missing)");
  }
  const int v = abi();
  if (v != kEffectAbiVersion) {
    dlclose(h);
    throw std::runtime_error("plugin " + path + ": compiled against effect interface version " +
                             std::to_string(v) + ", this nomoto has version " +
                             std::to_string(kEffectAbiVersion) + "; rebuild the plugin against these headers");
  }
  char buf[PATH_MAX];
  const std::string origin = realpath(where.c_str(), buf) ? std::string(buf) : path;
  EffectFactory factory = eff();
  const std::string name = factory()->name();
  if (effect_registered(name)) {
    if (effect_origin(name) == origin) return name;  // the same library again
    throw std::runtime_error("plugin " + path + ": its effect '" + name + "' is already registered by " +
                             effect_origin(name));
  }
  register_effect(factory, origin);  // the library stays loaded for the process' life
  return name;
}

}  // namespace nomoto
