"""The drive report: a replayed log drawn as a self-contained HTML page and a PNG."""
