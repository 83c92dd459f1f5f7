#pragma once
/// Effects from shared libraries, loaded at run time with no rebuild of nomoto.
///
/// A plugin is one C++ file: an Effect subclass (effect.hpp) and
///
///   NOMOTO_PLUGIN_EFFECT(MyEffect)
///
/// compiled to a shared library against the installed headers
/// (`find_package(nomoto)`, target `nomoto::model`; examples/plugins/). The
/// macro exports the interface version the plugin was compiled against;
/// load_plugin() refuses a library whose version differs from
/// kEffectAbiVersion, before any of its code runs beyond that query.

#include <memory>
#include <string>

#include "nomoto/model/effect.hpp"

namespace nomoto {

/// Registers a factory with where it came from ("built-in" or a path).
bool register_effect(EffectFactory factory, const std::string& origin);
bool effect_registered(const std::string& name);

/// Loads the plugin at `path` and registers its effect; returns the effect's
/// name. Loading the same library twice is harmless. Throws std::runtime_error
/// naming the path and the reason: cannot be opened (with the loader's
/// message), not a nomoto plugin, compiled against another interface version,
/// or an effect name that is already taken.
std::string load_plugin(const std::string& path);

}  // namespace nomoto

#define NOMOTO_PLUGIN_EFFECT(Class)                                             \
  extern "C" int nomoto_plugin_abi_version() { return ::nomoto::kEffectAbiVersion; } \
  extern "C" ::nomoto::EffectFactory nomoto_plugin_effect() {                   \
    return []() -> std::unique_ptr<::nomoto::Effect> { return std::make_unique<Class>(); }; \
  }
