// The ASan build's LeakSanitizer setup for Mesa's DRI driver (see leak_check.h).
#include "leak_check.h"

#if defined(__SANITIZE_ADDRESS__)
#include <dlfcn.h>
#include <link.h>

#include <cstring>
#include <string>
#include <vector>

// Read by LeakSanitizer at start (the documented hook; LSAN_OPTIONS=suppressions=FILE adds to it).
extern "C" const char* __lsan_default_suppressions() { return "leak:swrast_dri.so\nleak:kms_swrast_dri.so\n"; }

namespace kinhaptics::gui {

void KeepGlDriverMappedForLeakCheck() {
  std::vector<std::string> drivers;
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void* out) {
        const char* name = info->dlpi_name;
        const std::size_t n = name != nullptr ? std::strlen(name) : 0;
        if (n > 7 && std::strstr(name, "/dri/") != nullptr && std::strcmp(name + n - 7, "_dri.so") == 0) {
          static_cast<std::vector<std::string>*>(out)->emplace_back(name);
        }
        return 0;
      },
      &drivers);
  // RTLD_NOLOAD: only a driver Mesa already loaded; RTLD_NODELETE: its later dlclose leaves it mapped.
  for (const std::string& d : drivers) dlopen(d.c_str(), RTLD_LAZY | RTLD_NOLOAD | RTLD_NODELETE);
}

}  // namespace kinhaptics::gui
#else
namespace kinhaptics::gui {
void KeepGlDriverMappedForLeakCheck() {}
}  // namespace kinhaptics::gui
#endif
