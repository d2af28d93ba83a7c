# Below runtime/ and host/: the error types and checks every library throws, and the durable
# write every file goes through.
oanet_folder_library(oanet_base base)
