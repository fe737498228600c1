"""Element kernels and sparse assembly, vectorised over (elements, quadrature points)."""
