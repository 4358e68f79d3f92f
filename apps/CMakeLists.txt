add_subdirectory(ssm)
