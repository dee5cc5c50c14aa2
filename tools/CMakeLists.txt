add_subdirectory(quadparam)
