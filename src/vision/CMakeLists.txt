# placeholder: no library here yet
