// A plugin built against an older effect interface: load_plugin must refuse it.
#include "nomoto/model/effect.hpp"
extern "C" int nomoto_plugin_abi_version() { return 1; }
extern "C" nomoto::EffectFactory nomoto_plugin_effect() { return nullptr; }
