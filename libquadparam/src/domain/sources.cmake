# domain/ sources and public headers: coarse mesh M_B (§3.4), quadrangulation and M_H0 (§4.1),
# extraction on a decimated copy (§6), the build_domain pipeline.
set(QP_DOMAIN_SOURCES
  src/domain/coarse_mesh.cpp
  src/domain/quadrangulation.cpp
  src/domain/chord_subdivision.cpp
  src/domain/base_mesh.cpp
  src/domain/valence_two.cpp
  src/domain/decimation.cpp
  src/domain/build_domain.cpp
)
set(QP_DOMAIN_HEADERS
  include/quadparam/domain/domain.h
  include/quadparam/domain/coarse_mesh.h
  include/quadparam/domain/quadrangulation.h
  include/quadparam/domain/chord_subdivision.h
  include/quadparam/domain/base_mesh.h
  include/quadparam/domain/valence_two.h
  include/quadparam/domain/decimation.h
  include/quadparam/domain/build_domain.h
)
