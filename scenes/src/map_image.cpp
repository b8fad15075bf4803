#include "map_image.h"
