"""Weight-free geometry of the sea: AOIs, land removal, H3 sea cells and their adjacency graph."""
