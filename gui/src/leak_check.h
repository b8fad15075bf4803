#pragma once
// LeakSanitizer and the OpenGL driver, in the ASan build only (KINHAPTICS_SANITIZE); nothing otherwise.

namespace kinhaptics::gui {

/// Call once a GL context exists. In an ASan build: keeps every loaded Mesa DRI driver (swrast_dri.so under
/// Xvfb) mapped until exit, so that what it allocated stays reachable (and, when it does leak, its frames
/// are named and `leak:swrast_dri.so` suppresses it). Without this, Mesa unloads the driver before the leak
/// check, LSan reports 112 bytes with "<unknown module>" frames, and no module suppression can match them.
/// A leak of our own is still reported (tests/gui: gui_lsan_reports_our_leak).
void KeepGlDriverMappedForLeakCheck();

}  // namespace kinhaptics::gui
