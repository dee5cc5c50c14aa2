# internal/: private adapters for heavy dependencies. Never installed.
set(QP_INTERNAL_SOURCES
  src/internal/embree_surface_query.cpp
  src/internal/subdivision.cpp
  src/internal/oiio_image.cpp
)
