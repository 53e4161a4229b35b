# Feature-based map (map ID 2, Table 5.1)
Header header
Landmark[] landmarks
