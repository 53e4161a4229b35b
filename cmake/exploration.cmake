# exploration: added by its issue (see DESIGN.md). Define targets with the helpers of coop_helpers.cmake.
