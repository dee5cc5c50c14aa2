# domain/ sources and public headers.
set(QP_DOMAIN_SOURCES
)
set(QP_DOMAIN_HEADERS
  include/quadparam/domain/domain.h
)
