"""The method's geometry (DESIGN §5): relations, contour pairs, common planes, EGA 1–4."""
