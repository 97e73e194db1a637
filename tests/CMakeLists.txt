# tests registered here
