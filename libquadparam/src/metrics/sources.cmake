# metrics/ sources and public headers.
set(QP_METRICS_SOURCES
)
set(QP_METRICS_HEADERS
)
