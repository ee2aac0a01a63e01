add_library(leapcast_imageio STATIC image_file.cpp draw.cpp)
target_include_directories(leapcast_imageio PUBLIC include)
# Text is DejaVu Sans through SDL_ttf (libsdl2-ttf-dev, fonts-dejavu-core).
find_package(SDL2 REQUIRED)
find_package(SDL2_ttf REQUIRED)
find_file(LEAPCAST_FONT_FILE DejaVuSans.ttf PATHS /usr/share/fonts/truetype/dejavu
          DOC "The TrueType font the plots and the HUD are drawn in" REQUIRED)
target_compile_definitions(leapcast_imageio PRIVATE LEAPCAST_FONT_FILE="${LEAPCAST_FONT_FILE}")
target_link_libraries(leapcast_imageio PUBLIC leapcast_types
                      PRIVATE leapcast_io PkgConfig::OIIO SDL2::SDL2 SDL2_ttf::SDL2_ttf leapcast_warnings)

leapcast_add_test(imageio_file_test SOURCES image_file_test.cpp LIBS leapcast_imageio)
