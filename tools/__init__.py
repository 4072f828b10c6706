"""Developer tools: the symbolic derivation, the example-export generator and the golden values."""
