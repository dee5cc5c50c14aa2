# segment/ sources and public headers.
set(QP_SEGMENT_SOURCES
)
set(QP_SEGMENT_HEADERS
)
