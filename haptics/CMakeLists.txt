# haptics/: see the issue for this layer; targets are added as the layer is built.
