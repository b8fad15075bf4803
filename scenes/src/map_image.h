#pragma once
// Private to scenes/: rasterizes workspace maps (mechanisms/workspace_map.h) to PNG with stb_image_write.
