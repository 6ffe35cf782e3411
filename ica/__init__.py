"""Motion to independent components and back: whitening, FastICA, editing, interpolation."""
