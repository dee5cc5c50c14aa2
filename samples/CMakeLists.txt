# Numbered sample programs using the library API (added as they are written).
