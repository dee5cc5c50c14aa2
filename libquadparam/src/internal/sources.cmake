# internal/: private adapters for heavy dependencies. Never installed.
set(QP_INTERNAL_SOURCES
  src/internal/embree_surface_query.cpp
  src/internal/subdivision.cpp
  src/internal/image_backend.cpp
  src/internal/png_encoder.cpp
  src/internal/webp_encoder.cpp
)
# The OpenImageIO adapter, built as a module that image_backend.cpp loads on first use.
set(QP_IMAGE_MODULE_SOURCES src/internal/oiio_image.cpp)
